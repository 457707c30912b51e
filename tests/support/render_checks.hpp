// Test helpers for rendered pictures: which pixels the surface covers, and how two pictures
// compare. Header-only (no link to contessa::gl needed beyond gl/image.hpp); used by tests/gl and
// tests/apps.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "gl/image.hpp"

namespace contessa::test {

/// True where a pixel is not the (white) background: differs from (255, 255, 255) by more than
/// `tolerance` in some channel. Multisampled edge pixels count when they are at least half
/// covered (a half-covered pixel is halfway to the background).
inline std::vector<bool> silhouette(const gl::RgbaImage& img, int tolerance = 40) {
  std::vector<bool> s(static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height));
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      bool on = false;
      for (int c = 0; c < 3; ++c) on = on || (255 - img.at(x, y, c)) > tolerance;
      s[static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) +
        static_cast<std::size_t>(x)] = on;
    }
  }
  return s;
}

inline std::size_t countOn(const std::vector<bool>& s) {
  std::size_t n = 0;
  for (const bool b : s) n += b ? 1U : 0U;
  return n;
}

/// Intersection over union of two silhouettes of the same size.
inline double iou(const std::vector<bool>& a, const std::vector<bool>& b) {
  std::size_t inter = 0, uni = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    inter += (a[i] && b[i]) ? 1U : 0U;
    uni += (a[i] || b[i]) ? 1U : 0U;
  }
  return uni == 0 ? 1.0 : static_cast<double>(inter) / static_cast<double>(uni);
}

/// Luma (0..255) of pixel (x, y).
inline double luma(const gl::RgbaImage& img, int x, int y) {
  return 0.299 * img.at(x, y, 0) + 0.587 * img.at(x, y, 1) + 0.114 * img.at(x, y, 2);
}

/// Fraction of pixels where some channel of `a` and `b` differs by more than `tolerance`.
inline double fractionDiffering(const gl::RgbaImage& a, const gl::RgbaImage& b, int tolerance) {
  if (a.width != b.width || a.height != b.height) return 1.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.rgba.size(); i += 4) {
    bool differs = false;
    for (std::size_t c = 0; c < 3; ++c)
      differs = differs || std::abs(int{a.rgba[i + c]} - int{b.rgba[i + c]}) > tolerance;
    n += differs ? 1U : 0U;
  }
  return static_cast<double>(n) / static_cast<double>(a.rgba.size() / 4);
}

}  // namespace contessa::test
