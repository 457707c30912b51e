// contessa::recon — analytic solids with known answers, sliced into contour stacks, for tests,
// benchmarks and (issue 4) the phantom. Every shape is a "radial" solid: at height z its
// cross-section is the star-shaped curve centre(z) + profile(z) * R(theta - twist * z) in the
// slice plane, for z in [zMinMm, zMaxMm].
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "recon/geometry.hpp"
#include "recon/strip_mesh.hpp"

namespace contessa::recon {

/// Parameters of a radial solid (mm, radians).
struct RadialShape {
  enum class Profile {
    Ellipsoid,  ///< profile(z) = sqrt(1 - t^2), t in [-1, 1] over [zMin, zMax]
    Cylinder,   ///< profile(z) = 1, flat ends at zMin and zMax
  };
  Profile profile = Profile::Ellipsoid;
  double zMinMm = -10.0;
  double zMaxMm = 10.0;
  double semiAxisXMm = 10.0;   ///< half-width along x at profile 1
  double semiAxisYMm = 10.0;   ///< half-width along y at profile 1
  double lobe2 = 0.0;          ///< relative cos(2 theta) modulation of the radius
  double lobe3 = 0.0;          ///< relative cos(3 theta) modulation
  double dentPosterior = 0.0;  ///< relative indentation on the -y side (prostate's posterior)
  double taper = 0.0;          ///< profile *= 1 + taper * t (base wider than apex)
  Vec2 centre{};               ///< centre at z = 0
  Vec2 shiftPerMm{};           ///< centre moves by this per mm of z (oblique solid)
  double twistRadPerMm = 0.0;  ///< cross-section rotates by this per mm of z
};

/// A sphere of radius r centred at the origin.
[[nodiscard]] RadialShape sphereShape(double radiusMm);
/// An ellipsoid with semi-axes a (x), b (y), c (z), centred at the origin.
[[nodiscard]] RadialShape ellipsoidShape(double aMm, double bMm, double cMm);
/// A circular cylinder of radius r from z = 0 to z = height.
[[nodiscard]] RadialShape cylinderShape(double radiusMm, double heightMm);
/// A lobed, posteriorly dented, tapered gland about 44 x 30 x 36 mm (prostate-like).
[[nodiscard]] RadialShape prostateShape();

/// The boundary point of the cross-section at height z in direction theta (mm).
[[nodiscard]] Vec2 radialPoint(const RadialShape& shape, double zMm, double theta);

/// Cross-sectional area at height z (mm^2), by fine numerical integration.
[[nodiscard]] double crossSectionArea(const RadialShape& shape, double zMm);

/// Volume of the solid (mL), by integrating cross-sections.
[[nodiscard]] double shapeVolumeMl(const RadialShape& shape);

/// z of `count` slices at the centres of equal slabs over [zMin, zMax]: the true surface goes
/// on half a slice spacing beyond the end slices.
[[nodiscard]] std::vector<double> slabCentres(const RadialShape& shape, std::size_t count);

/// The solid cut at each z into one contour of `pointsPerContour` points (CCW), the first point
/// at angle `phaseRad` (vary it to make contours that do not line up).
[[nodiscard]] ContourStack sliceShape(const RadialShape& shape, std::span<const double> zs,
                                      std::size_t pointsPerContour, double phaseRad = 0.0);

/// A fine closed triangle mesh of the true surface (rings x segments), for Hausdorff distances.
[[nodiscard]] StripMesh trueSurfaceMesh(const RadialShape& shape, std::size_t rings,
                                        std::size_t segments);

}  // namespace contessa::recon
