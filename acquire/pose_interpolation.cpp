// Pose interpolation (see pose_interpolation.hpp). Method: each sample's 3x3 part is split
// into column scales and a rotation (columns normalised; a tracker's transforms are rigid,
// so the scales are 1 up to rounding); the rotation becomes a unit quaternion (Shepperd's
// method), two neighbours are slerped (shortest arc), scales and translation are linear.
#include "acquire/pose_interpolation.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace contessa::acquire {
namespace {

using Quat = std::array<double, 4>;  // w, x, y, z

struct Split {
  Quat q{};
  double scale[3] = {1, 1, 1};
  double t[3] = {0, 0, 0};
};

Split split(const Mat4& m) {
  Split s;
  double r[3][3];
  for (int c = 0; c < 3; ++c) {
    const double n =
        std::sqrt(m.at(0, c) * m.at(0, c) + m.at(1, c) * m.at(1, c) + m.at(2, c) * m.at(2, c));
    s.scale[c] = n;
    for (int row = 0; row < 3; ++row) r[row][c] = n > 0 ? m.at(row, c) / n : (row == c ? 1.0 : 0.0);
  }
  for (int row = 0; row < 3; ++row) s.t[row] = m.at(row, 3);
  const double tr = r[0][0] + r[1][1] + r[2][2];
  Quat& q = s.q;
  if (tr > 0) {
    const double k = 2.0 * std::sqrt(1.0 + tr);
    q = {0.25 * k, (r[2][1] - r[1][2]) / k, (r[0][2] - r[2][0]) / k, (r[1][0] - r[0][1]) / k};
  } else if (r[0][0] > r[1][1] && r[0][0] > r[2][2]) {
    const double k = 2.0 * std::sqrt(1.0 + r[0][0] - r[1][1] - r[2][2]);
    q = {(r[2][1] - r[1][2]) / k, 0.25 * k, (r[0][1] + r[1][0]) / k, (r[0][2] + r[2][0]) / k};
  } else if (r[1][1] > r[2][2]) {
    const double k = 2.0 * std::sqrt(1.0 + r[1][1] - r[0][0] - r[2][2]);
    q = {(r[0][2] - r[2][0]) / k, (r[0][1] + r[1][0]) / k, 0.25 * k, (r[1][2] + r[2][1]) / k};
  } else {
    const double k = 2.0 * std::sqrt(1.0 + r[2][2] - r[0][0] - r[1][1]);
    q = {(r[1][0] - r[0][1]) / k, (r[0][2] + r[2][0]) / k, (r[1][2] + r[2][1]) / k, 0.25 * k};
  }
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (double& v : q) v /= n;
  return s;
}

Quat slerp(Quat a, Quat b, double u) {
  double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  if (d < 0) {  // the shorter arc
    for (double& v : b) v = -v;
    d = -d;
  }
  Quat q;
  if (d > 0.9995) {  // nearly equal: linear, then normalised
    for (int i = 0; i < 4; ++i)
      q[static_cast<std::size_t>(i)] =
          a[static_cast<std::size_t>(i)] +
          u * (b[static_cast<std::size_t>(i)] - a[static_cast<std::size_t>(i)]);
  } else {
    const double th = std::acos(d), s = std::sin(th);
    const double wa = std::sin((1 - u) * th) / s, wb = std::sin(u * th) / s;
    for (std::size_t i = 0; i < 4; ++i) q[i] = wa * a[i] + wb * b[i];
  }
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (double& v : q) v /= n;
  return q;
}

Mat4 compose(const Quat& q, const double scale[3], const double t[3]) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                          {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                          {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
  Mat4 m;
  for (int row = 0; row < 3; ++row) {
    for (int c = 0; c < 3; ++c) m.m[static_cast<std::size_t>(4 * row + c)] = r[row][c] * scale[c];
    m.m[static_cast<std::size_t>(4 * row + 3)] = t[row];
  }
  return m;
}

}  // namespace

std::optional<Mat4> interpolatePose(std::span<const TimedPose> poses, double t, double slackS) {
  if (poses.empty() || !std::isfinite(t)) return std::nullopt;
  if (t < poses.front().timestampS - slackS || t > poses.back().timestampS + slackS)
    return std::nullopt;
  if (t <= poses.front().timestampS) return poses.front().pose;
  if (t >= poses.back().timestampS) return poses.back().pose;
  const auto hi = std::upper_bound(poses.begin(), poses.end(), t,
                                   [](double v, const TimedPose& p) { return v < p.timestampS; });
  const TimedPose& b = *hi;
  const TimedPose& a = *(hi - 1);
  const double span = b.timestampS - a.timestampS;
  const double u = span > 0 ? (t - a.timestampS) / span : 0.0;
  const Split sa = split(a.pose), sb = split(b.pose);
  double scale[3], tr[3];
  for (int i = 0; i < 3; ++i) {
    scale[i] = sa.scale[i] + u * (sb.scale[i] - sa.scale[i]);
    tr[i] = sa.t[i] + u * (sb.t[i] - sa.t[i]);
  }
  return compose(slerp(sa.q, sb.q, u), scale, tr);
}

}  // namespace contessa::acquire
