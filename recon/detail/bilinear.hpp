// Private helper of recon/segment_radial.cpp and recon/segment_edge_level.cpp: bilinear
// sampling of a float image. Pure; no allocation.
#pragma once

#include <algorithm>
#include <cstddef>
#include <span>

namespace contessa::recon::detail {

/// The w x h float image `img` (rows `stride` floats apart) at (x, y) pixels, bilinear,
/// with (x, y) clamped to [0, w - 1] x [0, h - 1]. w, h >= 1.
inline float sampleBilinear(std::span<const float> img, int w, int h, int stride, double x,
                            double y) {
  x = std::clamp(x, 0.0, static_cast<double>(w - 1));
  y = std::clamp(y, 0.0, static_cast<double>(h - 1));
  const int x0 = std::min(static_cast<int>(x), w - 2 < 0 ? 0 : w - 2);
  const int y0 = std::min(static_cast<int>(y), h - 2 < 0 ? 0 : h - 2);
  const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const auto at = [&](int c, int r) {
    return img[static_cast<std::size_t>(r) * static_cast<std::size_t>(stride) +
               static_cast<std::size_t>(c)];
  };
  const float top = at(x0, y0) + fx * (at(x1, y0) - at(x0, y0));
  const float bottom = at(x0, y1) + fx * (at(x1, y1) - at(x0, y1));
  return top + fy * (bottom - top);
}

}  // namespace contessa::recon::detail
