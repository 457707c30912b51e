// contessa::gl — loading the entry point table (gl_api.hpp).
#include "gl/gl_api.hpp"

#include <cstdio>
#include <string>

#include "platform/log.hpp"

namespace contessa::gl {

Expected<GlApi> loadGlApi(GetProcAddress getProc) {
  GlApi api;
#define CONTESSA_GL_LOAD(type, name)                                                       \
  api.name = reinterpret_cast<type>(getProc("gl" #name));                                  \
  if (api.name == nullptr) {                                                               \
    return fail(ErrorCode::Device, "OpenGL implementation lacks gl" #name);                \
  }
  CONTESSA_GL_FUNCTIONS(CONTESSA_GL_LOAD)
#undef CONTESSA_GL_LOAD
  return api;
}

#ifndef NDEBUG
namespace detail {
void checkGlError(const GlApi& api, const char* file, int line) {
  for (GLenum e = api.GetError(); e != GL_NO_ERROR; e = api.GetError()) {
    log::warn("GL error 0x" + [e] {
      char buf[16];
      std::snprintf(buf, sizeof buf, "%04X", e);
      return std::string(buf);
    }() + " at " + file + ":" + std::to_string(line));
  }
}
}  // namespace detail
#endif

}  // namespace contessa::gl
