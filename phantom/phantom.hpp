// contessa::phantom — a simulated stepper sweep: parallel B-mode frames through an analytic
// shape, with the exact contours of every frame as ground truth.
//
// Geometry (all mm, the shape's own frame scaled by shapeScale()): frame k is the plane
// z = z_k, the z_k at the centres of `frames` equal slabs over the shape's z extent, so the
// first and last frames still cut it. Image column -> x, image row -> y (depth, the beam
// direction); row 0 is the skin line where the probe sits. The shape's xy bounding box is
// centred laterally and at half the image depth; a shape wider or deeper than
// maxFillFraction of the field of view is shrunk uniformly (x, y and z) to fit, else it keeps
// its true size.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "acquire/frame.hpp"
#include "phantom/bmode.hpp"
#include "platform/error.hpp"
#include "platform/mat4.hpp"
#include "recon/analytic_shapes.hpp"
#include "recon/geometry.hpp"
#include "recon/implicit_shapes.hpp"

namespace contessa::phantom {

/// Interval between frame timestamps (a stepper moving one slice per 100 ms).
inline constexpr std::int64_t kFrameIntervalNs = 100'000'000;

/// What to simulate. Plain data; checked by PhantomSource::open.
struct PhantomOptions {
  std::string shape = "prostate";  ///< one of phantomShapeNames()
  std::uint64_t seed = 1;          ///< fixes every frame's speckle and noise
  int width = 256;                 ///< image columns, [16, 4096]
  int height = 256;                ///< image rows (depth), [16, 4096]
  double pixelMm = 0.2;          ///< square pixel pitch: the field of view is width x height x this
  std::size_t frames = 24;       ///< slices in the sweep, [1, 10000]
  double maxFillFraction = 0.8;  ///< largest share of the field of view the shape may span, (0, 1)
  BModeOptions bmode;            ///< the image model's knobs (contrast, PSF, noise, gain)
};

/// The valid PhantomOptions::shape names: "prostate" (recon::prostateShape(), 44 x 30 x 36 mm
/// nominal, ~52 x 32 mm across with its lobes: scaled by 0.885 in the default 51 mm field),
/// "tube-split" (recon::tubeSplit2(): 1 contour, then 2), "torus" (recon::torusLying(): 1, 2, then
/// 1 contours). Static storage.
[[nodiscard]] std::span<const std::string_view> phantomShapeNames();

/// A FrameSource producing the sweep frame by frame (index k from 0, timestamp
/// k * kFrameIntervalNs, pose = the pixel -> mm map of plane z_k). Copyable (a copy goes on from
/// the same frame); one thread drives it, as for every FrameSource.
class PhantomSource : public acquire::FrameSource {
 public:
  /// Checks the options and prepares the sweep: picks and places the shape, computes the
  /// ground truth of every frame (exact contours, see truth()). Errors: BadInput naming the
  /// bad field (an unknown shape lists the valid names). Costs ~10 ms for the prostate, ~70 ms for
  /// the implicit shapes (their truth is sliced on a 0.05 mm grid).
  [[nodiscard]] static Expected<PhantomSource> open(const PhantomOptions& options);

  /// Renders the next frame into `out` (reusing its buffer: width x height bytes, stride =
  /// width), or returns false after the last one. Deterministic: frame k depends only on the
  /// options and k. Never fails. About 3 ms for a 256 x 256 frame (Release, one core).
  [[nodiscard]] Expected<bool> next(acquire::Frame& out) override;
  /// The number of frames, PhantomOptions::frames.
  [[nodiscard]] std::uint64_t frameCountHint() const override;
  /// "phantom prostate: 24 frames 256x256 at 0.2 mm, seed 1, scale 0.885".
  [[nodiscard]] std::string describe() const override;
  /// Always empty (a phantom has no quirks to report); valid as long as the source.
  [[nodiscard]] const std::vector<std::string>& warnings() const override;

  /// The ground truth: one slice per frame, in frame order, slice k at zMm = the frame's z and
  /// holding the shape's exact cross-section in the frames' mm coordinates (what pose maps
  /// pixels to). Contours are closed (last point not repeated), material on the left (CCW
  /// outer boundaries). Implicit shapes: marching squares on a 0.05 mm grid (vertices on the
  /// surface to interpolation accuracy, ~1e-3 mm); the prostate: 720 points on the exact
  /// curve. Valid as long as the source.
  [[nodiscard]] const recon::ContourStack& truth() const { return truth_; }
  /// The pose of frame k (k < frames, asserted): pixel (column, row, 0, 1) -> mm.
  [[nodiscard]] Mat4 poseOf(std::size_t k) const;
  /// The uniform factor applied to the named shape to fit the field of view (1 if it fits).
  [[nodiscard]] double shapeScale() const { return scale_; }
  /// The options this source was opened with.
  [[nodiscard]] const PhantomOptions& options() const { return options_; }

 private:
  PhantomSource() = default;
  // The in-plane signed distance of frame k's plane at every pixel centre into distance_.
  void fillDistance(std::size_t k);

  PhantomOptions options_;
  std::variant<recon::RadialShape, recon::ImplicitShape> shape_;  // radial: already scaled
  double scale_ = 1.0;                                            // world mm = scale_ * shape mm
  double originXMm_ = 0.0;                                        // mm of pixel (0, 0)
  double originYMm_ = 0.0;
  recon::Vec2 boxMinMm_;  // the scaled shape's xy bounding box over all z
  recon::Vec2 boxMaxMm_;
  std::vector<double> zsMm_;  // the frames' planes
  recon::ContourStack truth_;
  std::size_t nextFrame_ = 0;
  std::vector<float> distance_;     // scratch: one frame's signed distance map
  std::vector<float> radiusTable_;  // scratch: the prostate's boundary radius by angle
  BModeRenderer renderer_;
  std::vector<std::string> warnings_;
};

}  // namespace contessa::phantom
