// contessa::gl — loading the entry point table (gl_api.hpp).
#include "gl/gl_api.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

#include "platform/log.hpp"

namespace contessa::gl {

Expected<GlApi> loadGlApi(GetProcAddress getProc) {
  GlApi api;
#define CONTESSA_GL_LOAD(type, name)                                        \
  api.name = reinterpret_cast<type>(getProc("gl" #name));                   \
  if (api.name == nullptr) {                                                \
    return fail(ErrorCode::Device, "OpenGL implementation lacks gl" #name); \
  }
  CONTESSA_GL_FUNCTIONS(CONTESSA_GL_LOAD)
#undef CONTESSA_GL_LOAD
  return api;
}

#ifdef CONTESSA_GL_CHECKS
namespace detail {
void checkGlError(const GlApi& api, const char* file, int line) {
  const GLenum e = api.GetError();
  if (e == GL_NO_ERROR) return;
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%04X", e);
  log::warn(std::string("GL error ") + buf + " at " + file + ":" + std::to_string(line));
  std::abort();
}
}  // namespace detail
#endif

}  // namespace contessa::gl
