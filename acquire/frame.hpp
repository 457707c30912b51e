// contessa::acquire — one acquired frame, and the interface every frame source implements.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "platform/error.hpp"
#include "platform/image_view.hpp"
#include "platform/mat4.hpp"

namespace contessa::acquire {

/// One frame: 8-bit gray pixels (row-major, `strideBytes` per row), the source's frame index
/// and timestamp, and its pose (image pixel (column, row, 0, 1) -> mm in the reference
/// frame). Value type; a consumer that reuses one Frame across `next()` calls reuses its
/// pixel buffer (no allocation once the capacity fits).
struct Frame {
  std::vector<std::uint8_t> pixels;
  int width = 0;
  int height = 0;
  int strideBytes = 0;
  std::uint64_t index = 0;       ///< frame index in the source, from 0
  std::int64_t timestampNs = 0;  ///< the source's (file's, driver's) time; valid if hasTimestamp
  bool hasTimestamp = false;
  Mat4 pose;  ///< pixels -> mm; valid if hasPose
  bool hasPose = false;
  bool isValid = true;  ///< false: the recording marks this frame INVALID (ImageStatus)

  /// A view of the pixels, valid until this Frame is next written or destroyed.
  [[nodiscard]] ImageView view() const {
    return ImageView{pixels.data(), width, height, strideBytes};
  }
};

/// A source of frames: a replayed recording, a phantom, a V4L2 or USB device.
/// One thread drives a source (start, next..., stop); sources are not shared across threads.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// Fills `out` with the next frame (reusing its buffer). Returns true with a frame, false
  /// at the end of the stream, or an Error (what and where: file and frame, device path).
  /// After an error the frames already returned stay valid; the source may not continue.
  [[nodiscard]] virtual Expected<bool> next(Frame& out) = 0;
  /// Number of frames if known in advance (a recording), else 0.
  [[nodiscard]] virtual std::uint64_t frameCountHint() const = 0;
  /// One line for logs and reports: what this source is (path, device, shape).
  [[nodiscard]] virtual std::string describe() const = 0;
  /// Warnings collected so far (tolerated quirks of a recording, say), oldest first.
  [[nodiscard]] virtual const std::vector<std::string>& warnings() const = 0;
};

}  // namespace contessa::acquire
