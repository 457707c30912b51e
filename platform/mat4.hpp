// contessa::platform — a 4x4 affine transform, row-major, as PLUS sequence files store poses.
// Shared vocabulary of acquire/ (frame poses) and recon/ (segmentation maps pixels to mm).
#pragma once

#include <array>
#include <cmath>

namespace contessa {

/// A 4x4 matrix, row-major: m[4 * row + col]. Maps column vectors (x, y, z, 1): a frame's
/// pose maps image pixel coordinates (column, row, 0, 1) to millimetres. Plain data.
struct Mat4 {
  std::array<double, 16> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

  [[nodiscard]] static constexpr Mat4 identity() { return Mat4{}; }
  /// Scale along the axes (pixel size in mm, say).
  [[nodiscard]] static constexpr Mat4 scale(double sx, double sy, double sz) {
    Mat4 r;
    r.m[0] = sx;
    r.m[5] = sy;
    r.m[10] = sz;
    return r;
  }
  [[nodiscard]] static constexpr Mat4 translation(double tx, double ty, double tz) {
    Mat4 r;
    r.m[3] = tx;
    r.m[7] = ty;
    r.m[11] = tz;
    return r;
  }
  [[nodiscard]] constexpr double at(int row, int col) const {
    return m[static_cast<std::size_t>(4 * row + col)];
  }
  /// The image of the point (x, y, z), w = 1; the last row is taken as (0 0 0 1).
  [[nodiscard]] constexpr std::array<double, 3> apply(double x, double y, double z) const {
    return {m[0] * x + m[1] * y + m[2] * z + m[3], m[4] * x + m[5] * y + m[6] * z + m[7],
            m[8] * x + m[9] * y + m[10] * z + m[11]};
  }
  friend constexpr Mat4 operator*(const Mat4& a, const Mat4& b) {
    Mat4 r;
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) {
        double s = 0.0;
        for (int k = 0; k < 4; ++k) s += a.at(i, k) * b.at(k, j);
        r.m[static_cast<std::size_t>(4 * i + j)] = s;
      }
    }
    return r;
  }
  friend constexpr bool operator==(const Mat4&, const Mat4&) = default;
};

}  // namespace contessa
