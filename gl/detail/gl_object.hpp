// contessa::gl — move-only owners of GL object names (STYLE.md "Ownership": GL objects live in
// RAII wrappers). Each holds the name and the entry point table of the context that made it;
// it must be destroyed while that context lives and is current on the destroying thread.
#pragma once

#include <utility>

#include "gl/gl_api.hpp"
#include "gl/gl_context.hpp"

namespace contessa::gl::detail {

enum class GlKind { Buffer, VertexArray, Framebuffer, Renderbuffer, Program, Shader };

/// Owns one GL object name of `Kind` (0 = none).
template <GlKind Kind>
class GlObject {
 public:
  GlObject() = default;
  GlObject(const GlApi& api, GLuint name) : api_(&api), name_(name) {}
  GlObject(GlObject&& other) noexcept
      : api_(std::exchange(other.api_, nullptr)), name_(std::exchange(other.name_, 0U)) {}
  GlObject& operator=(GlObject&& other) noexcept {
    if (this != &other) {
      reset();
      api_ = std::exchange(other.api_, nullptr);
      name_ = std::exchange(other.name_, 0U);
    }
    return *this;
  }
  GlObject(const GlObject&) = delete;
  GlObject& operator=(const GlObject&) = delete;
  ~GlObject() { reset(); }

  [[nodiscard]] GLuint get() const { return name_; }

  /// A new object of this kind (glGen*/glCreate*). Shader: `type` is GL_VERTEX_SHADER etc.
  [[nodiscard]] static GlObject make(const GlApi& api, GLenum type = 0) {
    GLuint n = 0;
    if constexpr (Kind == GlKind::Buffer) api.GenBuffers(1, &n);
    if constexpr (Kind == GlKind::VertexArray) api.GenVertexArrays(1, &n);
    if constexpr (Kind == GlKind::Framebuffer) api.GenFramebuffers(1, &n);
    if constexpr (Kind == GlKind::Renderbuffer) api.GenRenderbuffers(1, &n);
    if constexpr (Kind == GlKind::Program) n = api.CreateProgram();
    if constexpr (Kind == GlKind::Shader) n = api.CreateShader(type);
    (void)type;
    return GlObject(api, n);
  }

  void reset() {
    if (api_ == nullptr || name_ == 0) return;
    if constexpr (Kind == GlKind::Buffer) api_->DeleteBuffers(1, &name_);
    if constexpr (Kind == GlKind::VertexArray) api_->DeleteVertexArrays(1, &name_);
    if constexpr (Kind == GlKind::Framebuffer) api_->DeleteFramebuffers(1, &name_);
    if constexpr (Kind == GlKind::Renderbuffer) api_->DeleteRenderbuffers(1, &name_);
    if constexpr (Kind == GlKind::Program) api_->DeleteProgram(name_);
    if constexpr (Kind == GlKind::Shader) api_->DeleteShader(name_);
    name_ = 0;
  }

 private:
  const GlApi* api_ = nullptr;
  GLuint name_ = 0;
};

/// Makes a context current when destroyed (not when moved from): the last member of an owner
/// of GL objects, so that they are deleted in their own context.
class CurrentOnDestroy {
 public:
  CurrentOnDestroy() = default;
  explicit CurrentOnDestroy(GlContext& context) : context_(&context) {}
  CurrentOnDestroy(CurrentOnDestroy&& o) noexcept : context_(std::exchange(o.context_, nullptr)) {}
  CurrentOnDestroy& operator=(CurrentOnDestroy&&) = delete;
  CurrentOnDestroy(const CurrentOnDestroy&) = delete;
  CurrentOnDestroy& operator=(const CurrentOnDestroy&) = delete;
  ~CurrentOnDestroy() {
    if (context_ != nullptr) (void)context_->makeCurrent();
  }

 private:
  GlContext* context_ = nullptr;
};

using GlBuffer = GlObject<GlKind::Buffer>;
using GlVertexArray = GlObject<GlKind::VertexArray>;
using GlFramebuffer = GlObject<GlKind::Framebuffer>;
using GlRenderbuffer = GlObject<GlKind::Renderbuffer>;
using GlProgram = GlObject<GlKind::Program>;
using GlShader = GlObject<GlKind::Shader>;

}  // namespace contessa::gl::detail
