// contessa::gl — choosing a backend (gl_context.hpp).
#include "gl/gl_context.hpp"

#include <dlfcn.h>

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
  return std::string(backendName(info.backend)) + ": " + info.vendor + ", " + info.renderer + ", " +
         info.version;
}

namespace detail {

Expected<void> LoadedContext::loadApi(GetProcAddress getProc, GlBackend backend) {
  auto api = loadGlApi(getProc);
  if (!api) return std::unexpected(api.error());
  api_ = *api;
  auto text = [&](GLenum name) {
    const GLubyte* s = api_.GetString(name);
    return s == nullptr ? std::string("?") : std::string(reinterpret_cast<const char*>(s));
  };
  info_ = GlContextInfo{backend, text(GL_VENDOR), text(GL_RENDERER), text(GL_VERSION)};
  return {};
}

Expected<Library> openLibrary(const char* envName, const char* fallback) {
  const char* v = std::getenv(envName);
  Library lib;
  lib.name = (v != nullptr && *v != '\0') ? v : fallback;
  lib.handle = dlopen(lib.name.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (lib.handle == nullptr) {
    const char* why = dlerror();
    return fail(ErrorCode::Device,
                "cannot load " + lib.name + " (" + (why != nullptr ? why : "unknown reason") + ")");
  }
  return lib;
}

}  // namespace detail
}  // namespace contessa::gl
