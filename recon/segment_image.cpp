// Gray image reading (OpenCV imgcodecs, private to this file), contour rasterisation by an
// even-odd scanline fill at pixel centres, and the Dice overlap.
#include "recon/segment_image.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

namespace contessa::recon {

Expected<GrayImage> readGrayImage(const std::filesystem::path& path) {
  cv::Mat m;
  try {
    m = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    return fail(ErrorCode::Io, path.string() + ": cannot decode the image: " + e.what());
  }
  if (m.empty() || m.type() != CV_8UC1) {
    return fail(ErrorCode::Io, path.string() + ": missing or not an image OpenCV can decode");
  }
  GrayImage out;
  out.width = m.cols;
  out.height = m.rows;
  out.pixels.resize(static_cast<std::size_t>(m.cols) * static_cast<std::size_t>(m.rows));
  for (int r = 0; r < m.rows; ++r) {
    std::memcpy(out.pixels.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(m.cols),
                m.ptr<std::uint8_t>(r), static_cast<std::size_t>(m.cols));
  }
  return out;
}

void rasterizeContours(std::span<const Polygon> contoursMm, const Mat4& pose, int width, int height,
                       GrayImage& out) {
  out.width = std::max(width, 0);
  out.height = std::max(height, 0);
  out.pixels.assign(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height), 0);
  if (out.pixels.empty()) return;
  // Inverse of the in-plane affine (col, row) -> (x, y).
  const double a = pose.at(0, 0), b = pose.at(0, 1), c = pose.at(1, 0), d = pose.at(1, 1);
  const double det = a * d - b * c;
  if (!std::isfinite(det) || std::abs(det) < 1e-300) return;
  const double tx = pose.at(0, 3), ty = pose.at(1, 3);
  const auto toPixel = [&](Vec2 p) {
    const double x = p.x - tx, y = p.y - ty;
    return Vec2{(d * x - b * y) / det, (-c * x + a * y) / det};
  };
  // Scanline fill: for each row, the columns where contour edges cross the row's centre line;
  // pixels between the 1st and 2nd, 3rd and 4th, ... crossing of a row are inside (even-odd).
  struct Crossing {
    int row;
    double x;
  };
  thread_local std::vector<Crossing> crossings;
  crossings.clear();
  for (const Polygon& poly : contoursMm) {
    const std::size_t n = poly.points.size();
    if (n < 3) continue;
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2 p = toPixel(poly.points[k]), q = toPixel(poly.points[(k + 1) % n]);
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(q.x) || !std::isfinite(q.y))
        continue;
      // Half-open in y, so a vertex exactly on a row centre is counted once.
      const double y0 = std::min(p.y, q.y), y1 = std::max(p.y, q.y);
      const double rFirst = std::max(0.0, std::ceil(y0));
      const double rLast = std::min(static_cast<double>(out.height - 1), std::ceil(y1) - 1.0);
      for (double r = rFirst; r <= rLast; r += 1.0) {
        const double x = p.x + (q.x - p.x) * (r - p.y) / (q.y - p.y);
        crossings.push_back({static_cast<int>(r), x});
      }
    }
  }
  std::sort(crossings.begin(), crossings.end(), [](const Crossing& u, const Crossing& v) {
    return u.row != v.row ? u.row < v.row : u.x < v.x;
  });
  for (std::size_t k = 0; k + 1 < crossings.size();) {
    if (crossings[k + 1].row != crossings[k].row) {  // unpaired (degenerate input): skip it
      ++k;
      continue;
    }
    std::uint8_t* row = out.pixels.data() + static_cast<std::size_t>(crossings[k].row) *
                                                static_cast<std::size_t>(out.width);
    // Pixel centres col with x_k <= col < x_{k+1}.
    const double c0 = std::max(0.0, std::ceil(crossings[k].x));
    const double c1 = std::min(static_cast<double>(out.width), std::ceil(crossings[k + 1].x));
    for (double col = c0; col < c1; col += 1.0) row[static_cast<std::size_t>(col)] = 255;
    k += 2;
  }
}

double diceCoefficient(ImageView a, ImageView b) {
  if (a.width != b.width || a.height != b.height) return 0.0;
  const bool isAEmpty = a.pixels == nullptr || a.width <= 0 || a.height <= 0;
  const bool isBEmpty = b.pixels == nullptr || b.width <= 0 || b.height <= 0;
  if (isAEmpty || isBEmpty) return isAEmpty && isBEmpty ? 1.0 : 0.0;
  std::size_t both = 0, inA = 0, inB = 0;
  for (int r = 0; r < a.height; ++r) {
    for (int c = 0; c < a.width; ++c) {
      const bool isA = a.at(c, r) != 0, isB = b.at(c, r) != 0;
      both += (isA && isB) ? 1U : 0U;
      inA += isA ? 1U : 0U;
      inB += isB ? 1U : 0U;
    }
  }
  if (inA + inB == 0) return 1.0;
  return 2.0 * static_cast<double>(both) / static_cast<double>(inA + inB);
}

GrayImage maskWhere(int width, int height, const std::function<bool(double, double)>& isInside) {
  GrayImage m;
  m.width = width;
  m.height = height;
  m.pixels.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0);
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c)
      m.pixels[static_cast<std::size_t>(r * width + c)] = isInside(c, r) ? 255 : 0;
  }
  return m;
}

double contourDice(const SliceContours& contours, const Mat4& pose, const GrayImage& truth) {
  GrayImage mask;
  rasterizeContours(contours.contours, pose, truth.width, truth.height, mask);
  return diceCoefficient(mask.view(), truth.view());
}

}  // namespace contessa::recon
