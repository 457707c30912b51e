// contessa::gl — choosing a backend (gl_context.hpp).
#include "gl/gl_context.hpp"

#include <cstdlib>

#include "gl/detail/backends.hpp"

namespace contessa::gl {

Expected<std::unique_ptr<GlContext>> openGlContext(GlBackend backend) {
  if (backend == GlBackend::Egl) return detail::openEglContext();
  if (backend == GlBackend::Osmesa) return detail::openOsmesaContext();
  auto egl = detail::openEglContext();
  if (egl) return egl;
  auto osmesa = detail::openOsmesaContext();
  if (osmesa) return osmesa;
  return fail(ErrorCode::Device, "no OpenGL context: EGL: " + egl.error().message +
                                     "; OSMesa: " + osmesa.error().message);
}

Expected<GlBackend> parseGlBackend(std::string_view text) {
  if (text == "egl") return GlBackend::Egl;
  if (text == "osmesa") return GlBackend::Osmesa;
  if (text == "auto") return GlBackend::Auto;
  return fail(ErrorCode::BadInput,
              "unknown backend '" + std::string(text) + "' (choose egl, osmesa or auto)");
}

std::string_view backendName(GlBackend backend) {
  switch (backend) {
    case GlBackend::Egl:
      return "EGL";
    case GlBackend::Osmesa:
      return "OSMesa";
    case GlBackend::Auto:
      break;
  }
  return "auto";
}

std::string describe(const GlContextInfo& info) {
  return std::string(backendName(info.backend)) + ": " + info.vendor + ", " + info.renderer +
         ", " + info.version;
}

namespace detail {

GlContextInfo queryInfo(const GlApi& api, GlBackend backend) {
  auto text = [&](GLenum name) {
    const GLubyte* s = api.GetString(name);
    return s == nullptr ? std::string("?") : std::string(reinterpret_cast<const char*>(s));
  };
  return GlContextInfo{backend, text(GL_VENDOR), text(GL_RENDERER), text(GL_VERSION)};
}

const char* libraryName(const char* envName, const char* fallback) {
  const char* v = std::getenv(envName);
  return (v != nullptr && *v != '\0') ? v : fallback;
}

}  // namespace detail
}  // namespace contessa::gl
