// contessa::gl — a GL buffer that grows geometrically and is written in ranges.
//
// The renderer's vertex and index buffers: pre-allocated, written with glBufferSubData only
// where data changed, and when a write runs past the capacity replaced by one twice as large
// (or as large as needed) whose old contents are copied on the GPU (glCopyBufferSubData), so
// nothing is uploaded twice from the CPU and growth costs amortised O(1) per byte.
// Thread rules and lifetime as GlObject (gl_object.hpp).
#pragma once

#include <cstddef>

#include "gl/detail/gl_object.hpp"

namespace contessa::gl::detail {

class GpuBuffer {
 public:
  GpuBuffer() = default;
  /// An empty buffer of `initialBytes` capacity.
  GpuBuffer(const GlApi& api, std::size_t initialBytes);

  /// Writes `bytes` bytes at `offsetBytes`, growing first if needed. Returns true when the
  /// buffer object was replaced (a vertex array must bind the new name()).
  bool write(std::size_t offsetBytes, const void* data, std::size_t bytes);

  /// Forgets the contents (capacity kept): the next write defines them anew.
  void clear() { usedBytes_ = 0; }

  [[nodiscard]] GLuint name() const { return buffer_.get(); }
  [[nodiscard]] std::size_t capacityBytes() const { return capacityBytes_; }
  /// Bytes sent from the CPU since construction (the GPU-side growth copies not counted).
  [[nodiscard]] std::size_t uploadedBytes() const { return uploadedBytes_; }

 private:
  const GlApi* api_ = nullptr;
  GlBuffer buffer_;
  std::size_t capacityBytes_ = 0;
  std::size_t usedBytes_ = 0;
  std::size_t uploadedBytes_ = 0;
};

}  // namespace contessa::gl::detail
