// contessa::acquire — reading the frames of a PLUS sequence metafile (FORMATS.md): raw or
// zlib-compressed, any MetaIO element type converted to 8-bit gray.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "acquire/frame.hpp"
#include "acquire/pose_interpolation.hpp"
#include "acquire/sequence_header.hpp"

namespace contessa::acquire {

/// How a sequence file is read.
struct SequenceReadOptions {
  /// The per-frame transform that places the image; empty: the file's DefaultFrameTransformName.
  std::string transformName;
};

/// Reads a sequence file frame by frame, in order (compressed data is inflated as a stream,
/// so memory stays at one frame). Move-only; one thread uses a reader.
///
/// Conversion to 8 bits: MET_UCHAR as is; MET_CHAR + 128; every wider type maps linearly
/// from [lo, hi] to [0, 255] (clamped), lo and hi being the minimum and maximum of the first
/// frame, fixed for the whole file so brightness does not flicker from frame to frame.
/// Three channels become luma 0.299 R + 0.587 G + 0.114 B.
///
/// Pose: the transform T named by the options (or DefaultFrameTransformName) composed with
/// the pixel size: pose = T * scale(ElementSpacing x, y, 1), as MetaIO applies spacing before
/// the transform (PLUS writes spacing 1 with the scaling in T; some files, e.g. Prostate10,
/// put the pixel size in ElementSpacing with identity T). No such field, or its
/// `<Name>Status` = INVALID: hasPose is false.
class SequenceReader {
 public:
  /// Opens `path` (.mha/.mhd and their .igs/.seq variants) and checks the header and the
  /// data size. Errors: Io (cannot open/read), BadInput (not a sequence file, sizes that do
  /// not add up: more data than the frames need), Unsupported (NDims 4, LIST data files).
  [[nodiscard]] static Expected<SequenceReader> open(const std::string& path,
                                                     const SequenceReadOptions& options = {});
  SequenceReader(SequenceReader&&) noexcept;
  SequenceReader& operator=(SequenceReader&&) noexcept;
  SequenceReader(const SequenceReader&) = delete;
  SequenceReader& operator=(const SequenceReader&) = delete;
  ~SequenceReader();

  /// Reads the next frame into `out` (reusing its buffer): pixels, index, timestamp
  /// (Timestamp field, s -> ns), isValid (ImageStatus/Status), pose (see above). Returns
  /// false after the last frame. Errors name the file, frame and byte offset: data cut off
  /// inside a frame, a zlib stream that does not inflate, a non-numeric transform or
  /// timestamp. Frames returned before an error stay valid.
  [[nodiscard]] Expected<bool> next(Frame& out);

  [[nodiscard]] const SequenceHeader& header() const;
  [[nodiscard]] const SequenceLayout& layout() const;
  [[nodiscard]] const std::string& path() const;
  /// Tolerated quirks (repeated keys, frames without a header block, ...), oldest first.
  [[nodiscard]] const std::vector<std::string>& warnings() const;

 private:
  struct State;
  explicit SequenceReader(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

/// Reads every valid pose of `transformName` (empty: DefaultFrameTransformName) with its
/// Timestamp from the header of a tracker sequence (1x1 frames, PLUS style). Frames without
/// a timestamp, with status INVALID or without the transform are skipped (counted in
/// `skipped` if given). Sorted by time. Errors: as SequenceReader::open, and BadInput for a
/// non-numeric transform or timestamp (line named).
[[nodiscard]] Expected<std::vector<TimedPose>> readTrackerPoses(const std::string& path,
                                                                const std::string& transformName,
                                                                std::size_t* skipped = nullptr);

}  // namespace contessa::acquire
