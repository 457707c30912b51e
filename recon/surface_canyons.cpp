// SurfaceBuilder's canyon decisions (surface_builder.hpp): which holes that start or end
// between two slices open into the outside (a notch closing over, as a C closes into an O, or
// a pit in an end face) instead of being closed by a cap, and which band they join. The
// tiling itself is appendBandStep's (surface_builder.cpp) and splitForBranches' (branch.cpp).
#include "recon/surface_builder.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "recon/correspond.hpp"

namespace contessa::recon {
namespace {

// A hole that starts or ends over less than this fraction of material on the other slice
// opens into the outside there (a canyon); otherwise it is closed by a cap.
constexpr double kCanyonMaxMaterial = 0.5;

}  // namespace

double SurfaceBuilder::materialFraction(const ContourRec& hole, const SliceRecord& other) {
  // The material of a slice is its outer contours and islands less its holes (they nest
  // without overlapping), so the overlaps add up with alternating signs (overlapAreaMm2
  // rejects contours whose boxes are apart before clipping).
  if (hole.areaMm2 <= 0.0) return 1.0;
  double material = 0.0;
  for (const ContourRec& c : other.contours) {
    const double overlap = overlapAreaMm2(hole.tess, c.tess);
    material += c.isHole ? -overlap : overlap;
  }
  return std::clamp(material / hole.areaMm2, 0.0, 1.0);
}

void SurfaceBuilder::joinCanyons(const SliceRecord& L, const SliceRecord& U,
                                 std::vector<CorrespondenceClass>& classes,
                                 std::vector<bool>& canyon,
                                 std::vector<std::vector<std::uint32_t>>& branchPits) {
  // Canyons (Bajaj, Coyle & Lin): a hole that starts in the upper slice over no material of
  // the lower one (inside the notch of the contour around it, as a C closes into an O, or
  // beyond its rim, as a pit in a bone's end face opens downward) is where the outside closes
  // over. It joins its outer contour's band as a branch, so the notch's walls (the pit's
  // rim) become the hole's. The same upside down for a hole that ends by opening upward.
  // Several such holes may join one band; the band must have one contour on the other side.
  for (std::size_t ci = 0; ci < classes.size(); ++ci) {
    CorrespondenceClass& hc = classes[ci];
    const bool starts = hc.lower.empty() && hc.upper.size() == 1;
    const bool ends = hc.upper.empty() && hc.lower.size() == 1;
    if (!starts && !ends) continue;
    const SliceRecord& own = starts ? U : L;
    const SliceRecord& other = starts ? L : U;
    const ContourRec& hole = own.contours[starts ? hc.upper[0] : hc.lower[0]];
    if (!hole.isHole || hole.parent < 0) continue;
    if (materialFraction(hole, other) >= kCanyonMaxMaterial) continue;  // an ordinary hole: a cap
    const auto parent = static_cast<std::uint32_t>(hole.parent);
    for (std::size_t cj = 0; cj < classes.size(); ++cj) {
      CorrespondenceClass& pc = classes[cj];
      std::vector<std::uint32_t>& ownSide = starts ? pc.upper : pc.lower;
      const std::vector<std::uint32_t>& otherSide = starts ? pc.lower : pc.upper;
      if (ownSide.empty() || ownSide[0] != parent || otherSide.empty()) continue;
      if (otherSide.size() > 1) {  // the outer contour is a trunk that branches
        if (ownSide.size() != 1) break;
        branchPits[cj].push_back(starts ? hc.upper[0] : hc.lower[0]);
      } else {
        if (ownSide.size() != 1 && !canyon[cj]) break;  // N->1 branching: capped
        ownSide.push_back(starts ? hc.upper[0] : hc.lower[0]);
        canyon[cj] = true;
      }
      hc.lower.clear();
      hc.upper.clear();
      break;
    }
  }
}

}  // namespace contessa::recon
