// contessa::gl — an OpenGL context without a window: EGL first, OSMesa where EGL cannot give one.
//
// EGL (egl_context.cpp): the Mesa surfaceless platform (EGL_MESA_platform_surfaceless: a GPU's
// render node when there is one, llvmpipe otherwise), else the EGL device platform
// (EGL_EXT_platform_device, e.g. NVIDIA), else the default display; an OpenGL ES 3.x context,
// current without a surface (EGL_KHR_surfaceless_context) or on a 1x1 pbuffer.
// OSMesa (osmesa_context.cpp): Mesa's off-screen GL, a desktop GL 4.3+ core context (needed for
// GL_PRIMITIVE_RESTART_FIXED_INDEX and GLSL ES 3.00).
// Either way the renderer draws into its own framebuffer object (render_target.hpp), so both
// backends run the same code. Both libraries are opened at run time (dlopen: libEGL.so.1,
// libOSMesa.so.8); the environment variables CONTESSA_EGL_LIBRARY and CONTESSA_OSMESA_LIBRARY
// name other files (a test points them at a missing file to check the "no OpenGL" path).
//
// Thread rules: a context is current on one thread at a time; makeCurrent() binds it to the
// calling thread (openGlContext leaves the new context current on the caller's thread). Every
// GL call through gl() must come from the thread where it is current. Not copyable or movable
// (owned through std::unique_ptr); destroying it releases the context and its surface.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "gl/gl_api.hpp"
#include "platform/error.hpp"

namespace contessa::gl {

enum class GlBackend { Auto, Egl, Osmesa };

/// What the implementation says of itself (glGetString), and which backend gave it.
struct GlContextInfo {
  GlBackend backend = GlBackend::Auto;
  std::string vendor;
  std::string renderer;
  std::string version;
  friend bool operator==(const GlContextInfo&, const GlContextInfo&) = default;
};

/// A current-able GL context (interface: the EGL and the OSMesa one).
class GlContext {
 public:
  GlContext() = default;
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;
  virtual ~GlContext() = default;

  /// Vendor, renderer and version strings, and the backend.
  [[nodiscard]] virtual const GlContextInfo& info() const = 0;
  /// The entry points; valid while this context lives.
  [[nodiscard]] virtual const GlApi& gl() const = 0;
  /// Makes this context current on the calling thread. Errors: Device (the driver refused).
  [[nodiscard]] virtual Expected<void> makeCurrent() = 0;
};

/// Opens a context. Auto tries EGL, then OSMesa. The context is current on the calling thread.
/// Errors: Device, saying for each backend tried why it gave no context (library missing, no
/// display, no GLES 3 / GL 4.3 context, a missing entry point).
[[nodiscard]] Expected<std::unique_ptr<GlContext>> openGlContext(
    GlBackend backend = GlBackend::Auto);

/// "egl", "osmesa" or "auto". Errors: BadInput naming the text and the choices.
[[nodiscard]] Expected<GlBackend> parseGlBackend(std::string_view text);

/// "EGL", "OSMesa" or "auto".
[[nodiscard]] std::string_view backendName(GlBackend backend);

/// One line for the user: "EGL: Mesa/X.org, llvmpipe (...), OpenGL ES 3.2 Mesa 22.3.6".
[[nodiscard]] std::string describe(const GlContextInfo& info);

}  // namespace contessa::gl
