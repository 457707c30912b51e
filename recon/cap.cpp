// Dome end caps (see cap.hpp for where the cap sits and why) and flat lids: a constrained
// triangulation (detail/polygon_cdt) for simple polygons, ear clipping (Meisters 1975,
// "Polygons have ears") for bridged rings and as the fallback.
#include "recon/cap.hpp"

#include <algorithm>
#include <cmath>

#include "recon/contour_ops.hpp"
#include "recon/detail/polygon_cdt.hpp"
#include "recon/strip_mesh.hpp"

namespace contessa::recon {
namespace {

// Lid scales from which a cap is one wall ring and a flat lid.
constexpr double kOneRingLidScale = 0.9;

bool pointInTriangle(Vec2 p, Vec2 a, Vec2 b, Vec2 c) {
  return cross(b - a, p - a) >= 0.0 && cross(c - b, p - b) >= 0.0 && cross(a - c, p - c) >= 0.0;
}

}  // namespace

std::vector<std::uint32_t> earClip(std::span<const Vec2> poly) {
  const std::size_t n = poly.size();
  std::vector<std::uint32_t> out;
  if (n < 3) return out;
  // A simple polygon: CGAL's constrained triangulation, robust where ears are not (long
  // collinear runs, vertices on the diagonal an ear would cut); ears for anything else (a
  // ring whose holes are bridged in, with twin vertices).
  if (auto cdt = detail::triangulateSimplePolygon(poly)) return *std::move(cdt);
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
        const Vec2 pq = poly[iq];
        if (pq == a || pq == b || pq == c) continue;  // a bridge's twin vertex
        if (pointInTriangle(pq, a, b, c)) empty = false;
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

namespace {

// A copy of the loop `liftMm` above (below, when negative) its plane, joined to it by a wall
// strip facing away from the loop's inside for a CCW loop (into it for a CW one). Returns the
// copy's ids; with liftMm == 0 the loop itself.
std::vector<std::uint32_t> liftLoop(std::span<const Vec2> loop, std::span<const std::uint32_t> ids,
                                    double zPlane, double liftMm, CapOutput& out) {
  std::vector<std::uint32_t> copy(ids.begin(), ids.end());
  if (liftMm == 0.0) return copy;
  for (std::size_t k = 0; k < loop.size(); ++k) {
    copy[k] = out.vertexBase++;
    out.vertices->push_back(toVec3f(Vec3{loop[k].x, loop[k].y, zPlane + liftMm}));
  }
  BandTiling matched;
  tileMatchedLoops(loop.size(), matched);
  if (liftMm > 0.0) {
    appendBandStrip(matched, ids, copy, *out.strips);
  } else {
    appendBandStrip(matched, copy, ids, *out.strips);
  }
  return copy;
}

// The dome over a CCW contour whose mesh indices are `ids` (see cap.hpp).
void appendDome(std::span<const Vec2> contour, std::span<const std::uint32_t> ids, double zPlane,
                double heightMm, Vec2 driftPerMm, double lidScale, const CapOptions& options,
                CapOutput out) {
  const std::size_t n = contour.size();
  const bool top = heightMm > 0.0;
  const Vec2 c = areaCentroid(contour);
  if (heightMm == 0.0 || options.ringScales.empty() || !isStarShapedAround(contour, c)) {
    // Not star-shaped: a flat lid on a copy of the contour raised by half the cap height (a
    // lid in the plane itself would make a part that lives in one slice a zero-thick sheet).
    const std::vector<std::uint32_t> lidIds = liftLoop(contour, ids, zPlane, 0.5 * heightMm, out);
    const std::vector<std::uint32_t> tri = earClip(contour);
    for (std::size_t k = 0; k + 2 < tri.size(); k += 3) {
      const std::uint32_t a = lidIds[tri[k]], b = lidIds[tri[k + 1]], cc = lidIds[tri[k + 2]];
      if (heightMm >= 0.0) {
        out.triangles->insert(out.triangles->end(), {a, b, cc});
      } else {
        out.triangles->insert(out.triangles->end(), {a, cc, b});
      }
    }
    return;
  }
  // Rings of scaled copies, each tiled to the previous one by a strictly alternating strip.
  BandTiling matched;
  tileMatchedLoops(n, matched);
  std::vector<std::uint32_t> prevIds(ids.begin(), ids.end()), ringIds(n);
  std::uint32_t next = out.vertexBase;
  // The dome leans the way the solid was heading (centroid drift), limited so the rings stay
  // well inside the end contour's outline.
  double inner = INFINITY;
  for (const Vec2& p : contour) inner = std::min(inner, length(p - c));
  Vec2 lean = driftPerMm * std::abs(heightMm);
  const double leanMax = 0.3 * inner;
  if (length(lean) > leanMax) lean = lean * (leanMax / length(lean));
  // With a lid scale sigma > 0 the profile u -> 1 - u^2 runs over scales [sigma, 1] (u =
  // (s - sigma) / (1 - sigma)) and a last ring at scale sigma sits at the full height, where
  // the flat top starts: sigma = 1 is a vertical wall and a flat lid (a flat-ended solid).
  const double sigma = std::clamp(lidScale, 0.0, 1.0);
  // Near sigma = 1 the rings would stack into one (nearly planar) wall: one ring at the top.
  std::vector<double> profile(options.ringScales.begin(), options.ringScales.end());
  if (sigma >= kOneRingLidScale) profile.clear();
  if (sigma > 0.0) profile.push_back(0.0);
  for (const double u : profile) {
    const double s = sigma + (1.0 - sigma) * u;
    const double rise = 1.0 - u * u;
    const double z = zPlane + heightMm * rise;
    const Vec2 centre = c + lean * rise;
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2 q = centre + (contour[k] - c) * s;
      out.vertices->push_back(toVec3f(Vec3{q.x, q.y, z}));
      ringIds[k] = next++;
    }
    if (top) {
      appendBandStrip(matched, prevIds, ringIds, *out.strips);
    } else {
      appendBandStrip(matched, ringIds, prevIds, *out.strips);
    }
    prevIds = ringIds;
  }
  if (isConvex(contour)) {
    // Zig-zag strip across the innermost ring: 0, 1, n-1, 2, n-2, ... (mirrored at the bottom).
    std::size_t left = 1, right = n - 1;
    out.strips->push_back(prevIds[0]);
    bool takeLeft = true;
    while (left <= right) {
      const std::size_t v = (takeLeft == top) ? left++ : right--;
      out.strips->push_back(prevIds[v]);
      takeLeft = !takeLeft;
    }
    out.strips->push_back(kRestart);
    return;
  }
  // Star-shaped but not convex: a fan around the apex.
  const std::uint32_t apex = next;
  out.vertices->push_back(toVec3f(Vec3{c.x + lean.x, c.y + lean.y, zPlane + heightMm}));
  out.fans->push_back(apex);
  for (std::size_t k = 0; k <= n; ++k) out.fans->push_back(prevIds[top ? k % n : (n - k) % n]);
  out.fans->push_back(kRestart);
}

// Reverses the winding of everything appended since the given sizes: a strip gets its first
// index repeated in front (one index, shifts its parity), a fan its rim reversed, a loose
// triangle two corners swapped.
void flipAppended(CapOutput out, std::size_t strips0, std::size_t fans0, std::size_t tris0) {
  std::vector<std::uint32_t> flipped;
  std::size_t start = strips0;
  auto& st = *out.strips;
  for (std::size_t i = strips0; i < st.size(); ++i) {
    if (st[i] != kRestart) continue;
    if (i > start) flipped.push_back(st[start]);
    flipped.insert(flipped.end(), st.begin() + static_cast<std::ptrdiff_t>(start),
                   st.begin() + static_cast<std::ptrdiff_t>(i) + 1);
    start = i + 1;
  }
  st.resize(strips0);
  st.insert(st.end(), flipped.begin(), flipped.end());
  auto& fa = *out.fans;
  start = fans0;
  for (std::size_t i = fans0; i < fa.size(); ++i) {
    if (fa[i] != kRestart) continue;
    if (i > start + 1) {
      std::reverse(fa.begin() + static_cast<std::ptrdiff_t>(start) + 1,
                   fa.begin() + static_cast<std::ptrdiff_t>(i));
    }
    start = i + 1;
  }
  auto& tr = *out.triangles;
  for (std::size_t k = tris0; k + 2 < tr.size(); k += 3) std::swap(tr[k + 1], tr[k + 2]);
}

}  // namespace

void appendCap(std::span<const Vec2> contour, std::span<const std::uint32_t> ids, bool isHole,
               double zPlane, double heightMm, Vec2 driftPerMm, double lidScale,
               const CapOptions& options, CapOutput out) {
  const std::size_t s0 = out.strips->size(), f0 = out.fans->size(), t0 = out.triangles->size();
  if (signedArea(contour) >= 0.0) {
    appendDome(contour, ids, zPlane, heightMm, driftPerMm, lidScale, options, out);
  } else {  // work on the counter-clockwise version
    std::vector<Vec2> ccw(contour.rbegin(), contour.rend());
    std::vector<std::uint32_t> ccwIds(ids.rbegin(), ids.rend());
    appendDome(ccw, ccwIds, zPlane, heightMm, driftPerMm, lidScale, options, out);
  }
  // A hole's cap closes a cavity: the same dome, facing into the cavity.
  if (isHole) flipAppended(out, s0, f0, t0);
}

void appendCap(std::span<const Vec2> contour, double zPlane, double heightMm, Vec2 driftPerMm,
               std::uint32_t contourBase, const CapOptions& options, CapOutput out) {
  std::vector<std::uint32_t> ids(contour.size());
  for (std::size_t k = 0; k < ids.size(); ++k) ids[k] = contourBase + static_cast<std::uint32_t>(k);
  appendCap(contour, ids, false, zPlane, heightMm, driftPerMm, 0.0, options, out);
}

void appendLidWithHoles(std::span<const Vec2> outer, std::span<const std::uint32_t> outerIdsIn,
                        std::span<const std::vector<Vec2>> holes,
                        std::span<const std::vector<std::uint32_t>> holeIdsIn, double zPlane,
                        double liftMm, CapOutput out) {
  const bool facesUp = liftMm >= 0.0;
  // Raise the outer loop (CCW) and the holes (CW) first; the lid spans the raised copies.
  std::vector<Vec2> outerCcw(outer.begin(), outer.end());
  std::vector<std::uint32_t> outerIds(outerIdsIn.begin(), outerIdsIn.end());
  if (signedArea(outerCcw) < 0.0) {
    std::reverse(outerCcw.begin(), outerCcw.end());
    std::reverse(outerIds.begin(), outerIds.end());
  }
  outerIds = liftLoop(outerCcw, outerIds, zPlane, liftMm, out);
  std::vector<std::vector<std::uint32_t>> holeIds;
  std::vector<std::vector<Vec2>> holesCw;
  for (std::size_t h = 0; h < holes.size(); ++h) {
    std::vector<Vec2> hp(holes[h].begin(), holes[h].end());
    std::vector<std::uint32_t> hid(holeIdsIn[h].begin(), holeIdsIn[h].end());
    if (signedArea(hp) > 0.0) {
      std::reverse(hp.begin(), hp.end());
      std::reverse(hid.begin(), hid.end());
    }
    holeIds.push_back(liftLoop(hp, hid, zPlane, liftMm, out));
    holesCw.push_back(std::move(hp));
  }
  holes = holesCw;
  // Bridge every hole into the outer ring (Eberly, "Triangulation by ear clipping", 2002:
  // the hole's rightmost vertex joins a visible ring vertex), then ear-clip the single ring.
  struct Node {
    Vec2 p;
    std::uint32_t id;
  };
  std::vector<Node> ring;
  for (std::size_t k = 0; k < outerCcw.size(); ++k) ring.push_back({outerCcw[k], outerIds[k]});
  std::vector<std::size_t> order(holes.size());
  for (std::size_t h = 0; h < holes.size(); ++h) order[h] = h;
  auto maxX = [&](std::size_t h) {
    double m = -INFINITY;
    for (const Vec2& q : holes[h]) m = std::max(m, q.x);
    return m;
  };
  std::sort(order.begin(), order.end(),
            [&](std::size_t x, std::size_t y) { return maxX(x) > maxX(y); });
  auto segmentsCross = [](Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
    const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
    const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
    return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)) && d1 != 0 && d2 != 0 && d3 != 0 &&
           d4 != 0;
  };
  for (std::size_t h : order) {
    const auto& hp = holes[h];
    const auto& hid = holeIds[h];
    // The hole clockwise, starting at its rightmost vertex M.
    std::vector<Node> hole;
    const bool holeCw = signedArea(hp) <= 0.0;
    for (std::size_t k = 0; k < hp.size(); ++k) {
      const std::size_t i = holeCw ? k : hp.size() - 1 - k;
      hole.push_back({hp[i], hid[i]});
    }
    std::size_t mIdx = 0;
    for (std::size_t k = 1; k < hole.size(); ++k) {
      if (hole[k].p.x > hole[mIdx].p.x) mIdx = k;
    }
    std::rotate(hole.begin(), hole.begin() + static_cast<std::ptrdiff_t>(mIdx), hole.end());
    const Vec2 m = hole[0].p;
    // The nearest ring vertex whose segment to M leaves it into the lid, crosses no ring or
    // hole edge, passes through no other vertex (a vertex exactly on it, where the crossing
    // test sees only touching edges: a square hole whose corners lie on the outer square's
    // diagonal), and runs through the lid's region (its midpoint inside the outer loop and
    // outside every hole: not across M's own hole).
    auto inRegion = [&](Vec2 q) {
      if (!containsPoint(outerCcw, q)) return false;
      for (const auto& hq : holes)
        if (containsPoint(hq, q)) return false;
      return true;
    };
    // Whether the bridge leaves ring vertex v into the lid, between the ring's edges there
    // (the ring is counter-clockwise, the lid on its left). A vertex a previous bridge made
    // twice is in the ring twice, and only one copy's edges hold the way to M.
    auto opensTowards = [&](std::size_t v, Vec2 to) {
      const Vec2 p = ring[(v + ring.size() - 1) % ring.size()].p, c = ring[v].p;
      const Vec2 n = ring[(v + 1) % ring.size()].p, d = to - c;
      if (cross(c - p, n - c) >= 0.0) return cross(n - c, d) > 0.0 && cross(d, p - c) > 0.0;
      return cross(n - c, d) > 0.0 || cross(d, p - c) > 0.0;
    };
    std::vector<std::size_t> cand(ring.size());
    for (std::size_t k = 0; k < ring.size(); ++k) cand[k] = k;
    std::sort(cand.begin(), cand.end(), [&](std::size_t x, std::size_t y) {
      return length(ring[x].p - m) < length(ring[y].p - m);
    });
    std::size_t bridge = cand.front();
    for (std::size_t v : cand) {
      const Vec2 vp = ring[v].p;
      // An edge from a to b blocks the bridge where it crosses it or where a (every vertex
      // starts one edge of its loop) lies on it between its ends.
      const double onMm = 1e-9 * (1.0 + length(vp - m));
      auto blocks = [&](Vec2 a, Vec2 b) {
        return segmentsCross(m, vp, a, b) ||
               (!(a == m) && !(a == vp) && distanceToSegment(a, m, vp) <= onMm);
      };
      bool clear = opensTowards(v, m);
      for (std::size_t k = 0; k < ring.size() && clear; ++k) {
        clear = !blocks(ring[k].p, ring[(k + 1) % ring.size()].p);
      }
      for (std::size_t hh = 0; hh < holes.size() && clear; ++hh) {
        const auto& q = holes[hh];
        for (std::size_t k = 0; k < q.size() && clear; ++k)
          clear = !blocks(q[k], q[(k + 1) % q.size()]);
      }
      if (clear && inRegion((m + vp) * 0.5)) {
        bridge = v;
        break;
      }
    }
    std::vector<Node> spliced(ring.begin(), ring.begin() + static_cast<std::ptrdiff_t>(bridge) + 1);
    spliced.insert(spliced.end(), hole.begin(), hole.end());
    spliced.push_back(hole[0]);
    spliced.push_back(ring[bridge]);
    spliced.insert(spliced.end(), ring.begin() + static_cast<std::ptrdiff_t>(bridge) + 1,
                   ring.end());
    ring = std::move(spliced);
  }
  std::vector<Vec2> pts;
  for (const Node& nd : ring) pts.push_back(nd.p);
  const std::vector<std::uint32_t> tri = earClip(pts);
  for (std::size_t k = 0; k + 2 < tri.size(); k += 3) {
    const std::uint32_t a = ring[tri[k]].id, b = ring[tri[k + 1]].id, c = ring[tri[k + 2]].id;
    if (a == b || b == c || a == c) continue;
    if (facesUp) {
      out.triangles->insert(out.triangles->end(), {a, b, c});
    } else {
      out.triangles->insert(out.triangles->end(), {a, c, b});
    }
  }
}

}  // namespace contessa::recon
