// contessa::gl — off-screen framebuffer (render_target.hpp).
#include "gl/detail/render_target.hpp"

#include <algorithm>
#include <cstring>
#include <string>

namespace contessa::gl::detail {
namespace {

GlRenderbuffer makeStorage(const GlApi& api, GLenum format, int samples, int w, int h) {
  GlRenderbuffer rb = GlRenderbuffer::make(api);
  api.BindRenderbuffer(GL_RENDERBUFFER, rb.get());
  api.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, w, h);
  return rb;
}

}  // namespace

Expected<RenderTarget> RenderTarget::create(const GlApi& api, int width, int height, int samples) {
  if (width < 1 || height < 1 || width > 8192 || height > 8192) {
    return fail(ErrorCode::BadInput, "picture size " + std::to_string(width) + "x" +
                                         std::to_string(height) + " is outside 1..8192");
  }
  GLint maxSamples = 0;
  api.GetIntegerv(GL_MAX_SAMPLES, &maxSamples);
  RenderTarget t;
  t.api_ = &api;
  t.width_ = width;
  t.height_ = height;
  t.samples_ = samples > 1 ? std::min(samples, static_cast<int>(maxSamples)) : 0;
  if (t.samples_ == 1) t.samples_ = 0;

  t.resolveFbo_ = GlFramebuffer::make(api);
  t.resolveColor_ = makeStorage(api, GL_RGBA8, 0, width, height);
  api.BindFramebuffer(GL_FRAMEBUFFER, t.resolveFbo_.get());
  api.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                              t.resolveColor_.get());
  if (t.samples_ == 0) {
    t.drawDepth_ = makeStorage(api, GL_DEPTH_COMPONENT24, 0, width, height);
    api.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                                t.drawDepth_.get());
  }
  if (api.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    return fail(ErrorCode::Device, "the off-screen framebuffer is incomplete");
  }
  if (t.samples_ > 0) {
    t.drawFbo_ = GlFramebuffer::make(api);
    t.drawColor_ = makeStorage(api, GL_RGBA8, t.samples_, width, height);
    t.drawDepth_ = makeStorage(api, GL_DEPTH_COMPONENT24, t.samples_, width, height);
    api.BindFramebuffer(GL_FRAMEBUFFER, t.drawFbo_.get());
    api.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                t.drawColor_.get());
    api.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                                t.drawDepth_.get());
    if (api.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      return fail(ErrorCode::Device, "the multisampled framebuffer (" + std::to_string(t.samples_) +
                                         " samples) is incomplete");
    }
  }
  CONTESSA_GL_CHECK(api);
  return t;
}

void RenderTarget::bindForDrawing() const {
  api_->BindFramebuffer(GL_FRAMEBUFFER, samples_ > 0 ? drawFbo_.get() : resolveFbo_.get());
  api_->Viewport(0, 0, width_, height_);
}

RgbaImage RenderTarget::read() const {
  if (samples_ > 0) {
    api_->BindFramebuffer(GL_READ_FRAMEBUFFER, drawFbo_.get());
    api_->BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolveFbo_.get());
    api_->BlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT,
                          GL_NEAREST);
  }
  api_->BindFramebuffer(GL_FRAMEBUFFER, resolveFbo_.get());
  RgbaImage image;
  image.width = width_;
  image.height = height_;
  const std::size_t row = 4U * static_cast<std::size_t>(width_);
  std::vector<std::uint8_t> bottomUp(row * static_cast<std::size_t>(height_));
  api_->PixelStorei(GL_PACK_ALIGNMENT, 1);
  api_->ReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, bottomUp.data());
  CONTESSA_GL_CHECK(*api_);
  // GL's rows run bottom-up; pictures top-down.
  image.rgba.resize(bottomUp.size());
  for (int y = 0; y < height_; ++y) {
    std::memcpy(image.rgba.data() + static_cast<std::size_t>(y) * row,
                bottomUp.data() + static_cast<std::size_t>(height_ - 1 - y) * row, row);
  }
  return image;
}

}  // namespace contessa::gl::detail
