// Private helper of recon/staircase.cpp and recon/detail/polygon_cdt.cpp (the only files that
// include CGAL): which regions each face of a CGAL 2D constrained triangulation lies in, by
// walking from the infinite face and flipping at constraints. Exact where a point test on a
// sliver face is not. Header-only (a template over the triangulation type).
#pragma once

#include <cstdint>
#include <map>
#include <vector>

namespace contessa::recon::detail {

/// For every face of `tr` (infinite ones included), bits of the regions it lies in: the
/// infinite face has none, and crossing edge i of face f flips the bits flipAt(f, i) returns
/// (0 for an unconstrained edge). Each face is reached once, by any path: the flips must not
/// depend on the path (each region bounded by closed constraint loops). O(F log F).
template <class Triangulation, class FlipAt>
std::map<typename Triangulation::Face_handle, std::uint8_t> regionBits(const Triangulation& tr,
                                                                       FlipAt&& flipAt) {
  using Face = typename Triangulation::Face_handle;
  std::map<Face, std::uint8_t> bits;
  std::vector<Face> todo{tr.infinite_face()};
  bits[tr.infinite_face()] = 0;
  while (!todo.empty()) {
    const Face f = todo.back();
    todo.pop_back();
    for (int i = 0; i < 3; ++i) {
      const Face g = f->neighbor(i);
      if (bits.count(g) != 0) continue;
      bits[g] = static_cast<std::uint8_t>(bits[f] ^ flipAt(f, i));
      todo.push_back(g);
    }
  }
  return bits;
}

}  // namespace contessa::recon::detail
