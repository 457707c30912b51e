// contessa::gl — the OSMesa backend: Mesa's off-screen desktop GL (gl_context.hpp).
//
// A core-profile context of version 4.5, else 4.3 (GL_PRIMITIVE_RESTART_FIXED_INDEX and GLSL ES
// 3.00 through ARB_ES3_compatibility are core from 4.3), made current on a small RGBA buffer
// this object owns; the renderer draws into its own framebuffer object, never into that buffer.
// The library handle is kept open (Mesa is not safe to unload).
#include <dlfcn.h>

#include <string>
#include <vector>

#include "gl/detail/backends.hpp"

#ifdef CONTESSA_WITH_OSMESA
#include <GL/osmesa.h>
#endif

namespace contessa::gl::detail {

#ifndef CONTESSA_WITH_OSMESA
Expected<std::unique_ptr<GlContext>> openOsmesaContext() {
  return fail(ErrorCode::Unsupported,
              "this build has no OSMesa backend (CONTESSA_WITH_OSMESA off)");
}
#else
namespace {

using CreateAttribsFn = OSMesaContext (*)(const int*, OSMesaContext);
using DestroyFn = void (*)(OSMesaContext);
using MakeCurrentFn = GLboolean (*)(OSMesaContext, void*, GLenum, GLsizei, GLsizei);
using ProcFn = void* (*)(const char*);

constexpr int kBufferSide = 16;

struct Osmesa {
  CreateAttribsFn createAttribs = nullptr;
  DestroyFn destroy = nullptr;
  MakeCurrentFn makeCurrent = nullptr;
  ProcFn getProcAddress = nullptr;
};

class OsmesaContext final : public LoadedContext {
 public:
  OsmesaContext(Osmesa fns, OSMesaContext context)
      : fns_(fns), context_(context), buffer_(4U * kBufferSide * kBufferSide) {}
  ~OsmesaContext() override { fns_.destroy(context_); }
  [[nodiscard]] Expected<void> makeCurrent() override {
    if (fns_.makeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, kBufferSide, kBufferSide) !=
        GL_TRUE) {
      return fail(ErrorCode::Device, "OSMesaMakeCurrent failed");
    }
    return {};
  }
  [[nodiscard]] Expected<void> load() { return loadApi(fns_.getProcAddress, GlBackend::Osmesa); }

 private:
  Osmesa fns_;
  OSMesaContext context_;
  std::vector<unsigned char> buffer_;
};

}  // namespace

Expected<std::unique_ptr<GlContext>> openOsmesaContext() {
  auto opened = openLibrary("CONTESSA_OSMESA_LIBRARY", "libOSMesa.so.8");
  if (!opened) return std::unexpected(opened.error());
  void* lib = opened->handle;
  Osmesa fns;
  fns.createAttribs = reinterpret_cast<CreateAttribsFn>(dlsym(lib, "OSMesaCreateContextAttribs"));
  fns.destroy = reinterpret_cast<DestroyFn>(dlsym(lib, "OSMesaDestroyContext"));
  fns.makeCurrent = reinterpret_cast<MakeCurrentFn>(dlsym(lib, "OSMesaMakeCurrent"));
  fns.getProcAddress = reinterpret_cast<ProcFn>(dlsym(lib, "OSMesaGetProcAddress"));
  if (fns.createAttribs == nullptr || fns.destroy == nullptr || fns.makeCurrent == nullptr ||
      fns.getProcAddress == nullptr) {
    return fail(ErrorCode::Device, opened->name + " lacks OSMesaCreateContextAttribs (Mesa 11.2+)");
  }
  OSMesaContext context = nullptr;
  for (const int minor : {5, 3}) {
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           4,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           minor,
                           0};
    context = fns.createAttribs(attribs, nullptr);
    if (context != nullptr) break;
  }
  if (context == nullptr) {
    return fail(ErrorCode::Device, "OSMesa gave no OpenGL 4.3 core context");
  }
  auto ctx = std::make_unique<OsmesaContext>(fns, context);
  if (auto current = ctx->makeCurrent(); !current) return std::unexpected(current.error());
  if (auto loaded = ctx->load(); !loaded) return std::unexpected(loaded.error());
  return std::unique_ptr<GlContext>(std::move(ctx));
}
#endif

}  // namespace contessa::gl::detail
