// contessa::gl — the off-screen framebuffer the renderer draws into, and its read-back.
//
// With samples > 1: a multisampled colour (RGBA8) and depth (24-bit) renderbuffer pair, resolved
// by glBlitFramebuffer into a single-sample colour buffer that read() reads. With samples <= 1
// the single-sample colour buffer gets a depth buffer and is drawn into directly. Same code on
// both backends (EGL surfaceless has no default framebuffer; OSMesa's is not used).
// Lifetime and thread rules as GlObject (gl_object.hpp).
#pragma once

#include "gl/detail/gl_object.hpp"
#include "gl/image.hpp"
#include "platform/error.hpp"

namespace contessa::gl::detail {

class RenderTarget {
 public:
  /// Errors: BadInput for a size outside 1..8192; Device when the framebuffer is incomplete.
  /// `samples` is clamped to GL_MAX_SAMPLES.
  [[nodiscard]] static Expected<RenderTarget> create(const GlApi& api, int width, int height,
                                                     int samples);

  /// Binds the framebuffer to draw into and sets the viewport.
  void bindForDrawing() const;
  /// Resolves (if multisampled) and reads the picture, top row first.
  [[nodiscard]] RgbaImage read() const;

  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  [[nodiscard]] int samples() const { return samples_; }

 private:
  RenderTarget() = default;
  const GlApi* api_ = nullptr;
  int width_ = 0;
  int height_ = 0;
  int samples_ = 0;
  GlFramebuffer drawFbo_, resolveFbo_;
  GlRenderbuffer drawColor_, drawDepth_, resolveColor_;
};

}  // namespace contessa::gl::detail
