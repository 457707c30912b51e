// Dome end caps (see cap.hpp for where the cap sits and why) and an ear-clipping fallback
// (Meisters 1975, "Polygons have ears").
#include "recon/cap.hpp"

#include <algorithm>
#include <cmath>

#include "recon/contour_ops.hpp"
#include "recon/strip_mesh.hpp"

namespace contessa::recon {
namespace {

bool pointInTriangle(Vec2 p, Vec2 a, Vec2 b, Vec2 c) {
  return cross(b - a, p - a) >= 0.0 && cross(c - b, p - b) >= 0.0 && cross(a - c, p - c) >= 0.0;
}

void appendFlatLid(std::span<const Vec2> contour, bool facesUp, std::uint32_t contourBase,
                   CapOutput out) {
  const std::vector<std::uint32_t> tri = earClip(contour);
  for (std::size_t k = 0; k + 2 < tri.size(); k += 3) {
    const std::uint32_t a = contourBase + tri[k], b = contourBase + tri[k + 1],
                        c = contourBase + tri[k + 2];
    if (facesUp) {
      out.triangles->insert(out.triangles->end(), {a, b, c});
    } else {
      out.triangles->insert(out.triangles->end(), {a, c, b});
    }
  }
}

}  // namespace

std::vector<std::uint32_t> earClip(std::span<const Vec2> poly) {
  const std::size_t n = poly.size();
  std::vector<std::uint32_t> out;
  if (n < 3) return out;
  out.reserve(3 * (n - 2));
  std::vector<std::uint32_t> idx(n);
  for (std::size_t i = 0; i < n; ++i) idx[i] = static_cast<std::uint32_t>(i);
  std::size_t guard = 0;
  while (idx.size() > 3 && guard < 4 * n * n) {
    bool clipped = false;
    const std::size_t k = idx.size();
    for (std::size_t i = 0; i < k; ++i, ++guard) {
      const std::uint32_t ia = idx[(i + k - 1) % k], ib = idx[i], ic = idx[(i + 1) % k];
      const Vec2 a = poly[ia], b = poly[ib], c = poly[ic];
      if (cross(b - a, c - b) <= 0.0) continue;  // reflex or flat: not an ear
      bool empty = true;
      for (std::size_t q = 0; q < k && empty; ++q) {
        const std::uint32_t iq = idx[q];
        if (iq == ia || iq == ib || iq == ic) continue;
        if (pointInTriangle(poly[iq], a, b, c)) empty = false;
      }
      if (!empty) continue;
      out.insert(out.end(), {ia, ib, ic});
      idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
      break;
    }
    if (!clipped) {  // numerically stuck (near-collinear chain): cut the flattest vertex
      std::size_t bestI = 0;
      double bestCross = -INFINITY;
      for (std::size_t i = 0; i < k; ++i) {
        const Vec2 a = poly[idx[(i + k - 1) % k]], b = poly[idx[i]], c = poly[idx[(i + 1) % k]];
        const double cr = cross(b - a, c - b);
        if (cr > bestCross) {
          bestCross = cr;
          bestI = i;
        }
      }
      out.insert(out.end(), {idx[(bestI + k - 1) % k], idx[bestI], idx[(bestI + 1) % k]});
      idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(bestI));
    }
  }
  if (idx.size() == 3) out.insert(out.end(), {idx[0], idx[1], idx[2]});
  return out;
}

void appendCap(std::span<const Vec2> contour, double zPlane, double heightMm, Vec2 driftPerMm,
               std::uint32_t contourBase, const CapOptions& options, CapOutput out) {
  const std::size_t n = contour.size();
  const bool top = heightMm > 0.0;
  const Vec2 c = areaCentroid(contour);
  if (heightMm == 0.0 || options.ringScales.empty() || !isStarShapedAround(contour, c)) {
    appendFlatLid(contour, heightMm >= 0.0, contourBase, out);
    return;
  }
  // Rings of scaled copies, each tiled to the previous one by a strictly alternating strip.
  BandTiling matched;
  tileMatchedLoops(n, matched);
  std::uint32_t prevBase = contourBase;
  std::uint32_t next = out.vertexBase;
  // The dome leans the way the solid was heading (centroid drift), limited so the rings stay
  // well inside the end contour's outline.
  double inner = INFINITY;
  for (const Vec2& p : contour) inner = std::min(inner, length(p - c));
  Vec2 lean = driftPerMm * std::abs(heightMm);
  const double leanMax = 0.3 * inner;
  if (length(lean) > leanMax) lean = lean * (leanMax / length(lean));
  for (const double s : options.ringScales) {
    const double rise = 1.0 - s * s;
    const double z = zPlane + heightMm * rise;
    const std::uint32_t ringBase = next;
    const Vec2 centre = c + lean * rise;
    for (const Vec2& p : contour) {
      const Vec2 q = centre + (p - c) * s;
      out.vertices->push_back(toVec3f(Vec3{q.x, q.y, z}));
    }
    next += static_cast<std::uint32_t>(n);
    if (top) {
      appendBandStrip(matched, prevBase, n, ringBase, n, *out.strips);
    } else {
      appendBandStrip(matched, ringBase, n, prevBase, n, *out.strips);
    }
    prevBase = ringBase;
  }
  if (isConvex(contour)) {
    // Zig-zag strip across the innermost ring: 0, 1, n-1, 2, n-2, ... (mirrored at the bottom).
    std::size_t left = 1, right = n - 1;
    out.strips->push_back(prevBase);
    bool takeLeft = true;
    while (left <= right) {
      const std::size_t v = (takeLeft == top) ? left++ : right--;
      out.strips->push_back(prevBase + static_cast<std::uint32_t>(v));
      takeLeft = !takeLeft;
    }
    out.strips->push_back(kRestart);
    return;
  }
  // Star-shaped but not convex: a fan around the apex.
  const std::uint32_t apex = next;
  out.vertices->push_back(toVec3f(Vec3{c.x + lean.x, c.y + lean.y, zPlane + heightMm}));
  out.fans->push_back(apex);
  for (std::size_t k = 0; k <= n; ++k) {
    const std::size_t v = top ? k % n : (n - k) % n;
    out.fans->push_back(prevBase + static_cast<std::uint32_t>(v));
  }
  out.fans->push_back(kRestart);
}

}  // namespace contessa::recon
