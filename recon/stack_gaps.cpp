// contessa::recon — gaps in a sweep or a stack (stack_gaps.hpp).
#include "recon/stack_gaps.hpp"

#include <cmath>

#include "recon/detail/median.hpp"

namespace contessa::recon {

std::vector<IndexRun> emptyRunsWithin(std::span<const SliceContours> slices) {
  std::vector<IndexRun> runs;
  const auto hasContours = [](const SliceContours& s) { return !s.contours.empty(); };
  const auto first = std::find_if(slices.begin(), slices.end(), hasContours);
  if (first == slices.end()) return runs;
  const auto last = std::find_if(slices.rbegin(), slices.rend(), hasContours).base() - 1;
  bool inRun = false;
  for (auto it = first; it != last; ++it) {
    const auto k = static_cast<std::size_t>(it - slices.begin());
    if (it->contours.empty()) {
      if (!inRun) runs.push_back({k, k});
      runs.back().last = k;
      inRun = true;
    } else {
      inRun = false;
    }
  }
  return runs;
}

std::vector<SpacingGap> spacingGaps(const ContourStack& stack, double factor) {
  std::vector<SpacingGap> gaps;
  const std::vector<SliceContours>& s = stack.slices;
  if (s.size() < 3 || !std::isfinite(factor) || factor < 1.0) return gaps;
  std::vector<double> steps(s.size() - 1);
  for (std::size_t k = 0; k + 1 < s.size(); ++k) steps[k] = s[k + 1].zMm - s[k].zMm;
  std::vector<double> reordered = steps;
  const double typical = detail::lowerMedian(reordered);
  if (!(typical > 0.0) || !std::isfinite(typical)) return gaps;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    if (steps[k] >= factor * typical) gaps.push_back({k, steps[k], typical});
  }
  return gaps;
}

}  // namespace contessa::recon
