// contessa::acquire — recording frames as a PLUS sequence metafile that PLUS and 3D Slicer read
// (FORMATS.md), crash-safe: every whole frame written survives a crash or power loss.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "acquire/frame.hpp"

namespace contessa::acquire {

/// A key and value written into the header (global) or into a frame's block (per frame).
using SequenceField = std::pair<std::string, std::string>;

/// How a recording is written.
struct SequenceWriterOptions {
  bool compress = false;  ///< one zlib stream, fully flushed after every frame
  /// Name of the per-frame pose transform, also written as DefaultFrameTransformName.
  std::string transformName = "ImageToReferenceTransform";
  /// Extra global keys (e.g. UltrasoundImageOrientation = MF). Keys and values must be one
  /// line each, key without '=' .
  std::vector<SequenceField> globalFields;
};

/// What recoverRecording found and repaired.
struct RecoveryReport {
  std::uint64_t frames = 0;        ///< whole frames kept
  std::uint64_t bytesDropped = 0;  ///< bytes of a partial last frame cut off the data file
};

/// Writes a recording frame by frame. Layout while recording: `<base>.mhd` (the header:
/// global lines with a padded DimSize first, then each frame's block appended as the frame
/// arrives) and `<base>.raw` or `<base>.zraw` (pixels appended per frame; compressed: one
/// zlib stream with a full flush after every frame). `close()` rewrites the padded DimSize
/// (and CompressedDataSize) in place and appends `ElementDataFile`; when the path asked for
/// ends in `.mha` it then joins header and data into that one file (ElementDataFile = LOCAL).
/// After a crash the pair on disk holds every whole frame: `recoverRecording` finishes it.
/// Move-only; one thread uses a writer. The destructor closes an open writer (errors are
/// logged, not thrown).
class SequenceWriter {
 public:
  /// Starts a recording of `width` x `height` 8-bit frames at `path` (.mha, .igs.mha, .mhd,
  /// .igs.mhd). Errors: Io (cannot create the files), BadInput (bad size, bad field).
  [[nodiscard]] static Expected<SequenceWriter> open(const std::string& path, int width, int height,
                                                     const SequenceWriterOptions& options);
  SequenceWriter(SequenceWriter&&) noexcept;
  SequenceWriter& operator=(SequenceWriter&&) noexcept;
  SequenceWriter(const SequenceWriter&) = delete;
  SequenceWriter& operator=(const SequenceWriter&) = delete;
  ~SequenceWriter();

  /// Appends one frame (its size must match; pose written when hasPose, with status OK, else
  /// identity with status INVALID; timestamp in seconds; ImageStatus from isValid) and its
  /// extra per-frame fields. Pixels and header block are on disk (write(2)) when it returns;
  /// `fsync` is left to close() so a slow disk does not stall acquisition.
  [[nodiscard]] Expected<void> append(const Frame& frame,
                                      std::span<const SequenceField> extraFields = {});
  /// Finishes the file(s); afterwards the writer holds nothing. Idempotent.
  [[nodiscard]] Expected<void> close();
  [[nodiscard]] std::uint64_t framesWritten() const;

 private:
  struct State;
  explicit SequenceWriter(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

/// Finishes a recording cut off by a crash: `headerPath` is the `<base>.mhd` a SequenceWriter
/// left. Keeps every whole frame (uncompressed: from the data file's size; compressed: by
/// inflating the stream up to its last full flush), cuts a partial frame off, drops header
/// blocks of frames that have no pixels, then writes DimSize, CompressedDataSize and
/// ElementDataFile as close() would. Errors: Io, BadInput (not a header this writer made).
[[nodiscard]] Expected<RecoveryReport> recoverRecording(const std::string& headerPath);

}  // namespace contessa::acquire
