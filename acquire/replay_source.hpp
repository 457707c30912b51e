// contessa::acquire — replaying a recorded sequence file as a frame source (the production
// input path for tests, benchmarks and `contessa replay`).
#pragma once

#include <string>
#include <vector>

#include "acquire/frame.hpp"
#include "acquire/pose_interpolation.hpp"
#include "acquire/sequence_reader.hpp"

namespace contessa::acquire {

/// Where the poses of replayed frames come from.
struct ReplayOptions {
  /// Per-frame transform to use; empty: the file's DefaultFrameTransformName.
  std::string transformName;
  /// A separate tracker sequence (PLUS style: 1x1 frames with transforms and timestamps):
  /// each frame's pose becomes the tracker's pose at the frame's timestamp (interpolated)
  /// times the pixel size; frames outside the tracker's time range get no pose.
  std::string trackerPath;
  /// How far outside the tracker's time range a frame may lie and take the nearest end, s.
  double trackerSlackS = 0.0;
  /// > 0: a stepper sweep of parallel frames this far apart along z (mm), pixel size from
  /// ElementSpacing; the file's own transforms are then ignored.
  double sliceSpacingMm = 0.0;
};

/// Frames that end up with no pose (no transform in the file, no tracker, no spacing given)
/// are placed as MetaIO places the slices of a 3D image: parallel, ElementSpacing[2] apart
/// along z, pixel size ElementSpacing[0..1]; a warning says so once.

/// Frames of a sequence file, in order, with poses as the options say. Move-only; one
/// thread drives it.
class ReplaySource final : public FrameSource {
 public:
  /// Opens the sequence (and the tracker sequence). Errors: as SequenceReader::open and
  /// readTrackerPoses, BadInput when a tracker has no valid pose or the spacing is not finite.
  [[nodiscard]] static Expected<ReplaySource> open(const std::string& path,
                                                   const ReplayOptions& options = {});

  [[nodiscard]] Expected<bool> next(Frame& out) override;
  [[nodiscard]] std::uint64_t frameCountHint() const override;
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] const std::vector<std::string>& warnings() const override;
  /// The underlying reader (header fields, layout).
  [[nodiscard]] const SequenceReader& reader() const { return reader_; }

 private:
  ReplaySource(SequenceReader reader, ReplayOptions options, std::vector<TimedPose> tracker);
  SequenceReader reader_;
  ReplayOptions options_;
  std::vector<TimedPose> tracker_;
  std::vector<std::string> warnings_;
  std::size_t readerWarningsSeen_ = 0;
  bool warnedMetaIoPlacement_ = false;
};

}  // namespace contessa::acquire
