// Private helpers of recon/segment_edge_level.cpp, recon/segment_refine.cpp,
// recon/segment_concavity.cpp, recon/segment_shape_prior.cpp (the upper median of a range) and
// recon/stack_gaps.cpp (the lower one).
#pragma once

#include <algorithm>
#include <cstddef>
#include <span>

namespace contessa::recon::detail {

/// The element of rank size / 2 of `v` (the upper median of an even count), found in place
/// with std::nth_element: `v` is reordered. `v` must not be empty. No allocation.
inline double upperMedian(std::span<double> v) {
  const auto middle = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), middle, v.end());
  return *middle;
}

/// The element of rank (size - 1) / 2 of `v` (the lower median of an even count), found in
/// place with std::nth_element: `v` is reordered. `v` must not be empty. No allocation.
inline double lowerMedian(std::span<double> v) {
  const auto middle = v.begin() + static_cast<std::ptrdiff_t>((v.size() - 1) / 2);
  std::nth_element(v.begin(), middle, v.end());
  return *middle;
}

}  // namespace contessa::recon::detail
