// contessa::gl — growable GL buffer (gpu_buffer.hpp).
#include "gl/detail/gpu_buffer.hpp"

#include <algorithm>

namespace contessa::gl::detail {

GpuBuffer::GpuBuffer(const GlApi& api, std::size_t initialBytes)
    : api_(&api),
      buffer_(GlBuffer::make(api)),
      capacityBytes_(std::max<std::size_t>(initialBytes, 64)) {
  api.BindBuffer(GL_COPY_WRITE_BUFFER, buffer_.get());
  api.BufferData(GL_COPY_WRITE_BUFFER, static_cast<GLsizeiptr>(capacityBytes_), nullptr,
                 GL_DYNAMIC_DRAW);
  CONTESSA_GL_CHECK(api);
}

bool GpuBuffer::write(std::size_t offsetBytes, const void* data, std::size_t bytes) {
  if (bytes == 0) return false;
  bool replaced = false;
  const std::size_t end = offsetBytes + bytes;
  if (end > capacityBytes_) {
    const std::size_t newCapacity = std::max(end, 2 * capacityBytes_);
    GlBuffer bigger = GlBuffer::make(*api_);
    api_->BindBuffer(GL_COPY_WRITE_BUFFER, bigger.get());
    api_->BufferData(GL_COPY_WRITE_BUFFER, static_cast<GLsizeiptr>(newCapacity), nullptr,
                     GL_DYNAMIC_DRAW);
    const std::size_t keep = std::min(usedBytes_, offsetBytes);
    if (keep > 0) {
      api_->BindBuffer(GL_COPY_READ_BUFFER, buffer_.get());
      api_->CopyBufferSubData(GL_COPY_READ_BUFFER, GL_COPY_WRITE_BUFFER, 0, 0,
                              static_cast<GLsizeiptr>(keep));
    }
    buffer_ = std::move(bigger);
    capacityBytes_ = newCapacity;
    replaced = true;
  }
  api_->BindBuffer(GL_COPY_WRITE_BUFFER, buffer_.get());
  api_->BufferSubData(GL_COPY_WRITE_BUFFER, static_cast<GLintptr>(offsetBytes),
                      static_cast<GLsizeiptr>(bytes), data);
  CONTESSA_GL_CHECK(*api_);
  usedBytes_ = std::max(usedBytes_, end);
  uploadedBytes_ += bytes;
  return replaced;
}

}  // namespace contessa::gl::detail
