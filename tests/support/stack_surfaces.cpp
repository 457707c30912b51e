#include "support/stack_surfaces.hpp"

#include <doctest/doctest.h>

#include "recon/hausdorff.hpp"
#include "recon/metrics.hpp"
#include "recon/surface_builder.hpp"
#include "support/error_text.hpp"

namespace contessa::test {

StackSurfaceScore compareStackSurfaces(const recon::ContourStack& got,
                                       const recon::ContourStack& truth) {
  auto a = recon::reconstruct(got, {});
  auto b = recon::reconstruct(truth, {});
  REQUIRE_MESSAGE(a.has_value(), errorText(a));
  REQUIRE_MESSAGE(b.has_value(), errorText(b));
  return {recon::surfaceDistance(*a, *b, 0.3).hausdorff,
          recon::computeMeshStats(*a).volumeMl / recon::computeMeshStats(*b).volumeMl};
}

}  // namespace contessa::test
