// contessa::gl — the OpenGL ES 3 entry points of one context, loaded at run time.
//
// Why a table and not the linked libGLESv2: the two backends come from different libraries
// (EGL hands out GLES 3 functions, OSMesa desktop GL 4.3+ ones with the same names and
// enums), and both are opened with dlopen so that a machine without either still runs every
// other command and gets a clear "no OpenGL" error (exit 3). Every function is fetched with
// the backend's GetProcAddress; only functions that GLES 3.0 and desktop GL 4.3 core share
// are listed, so one renderer and one shader source (GLSL ES 3.00, which GL 4.3 accepts through
// ARB_ES3_compatibility) serve both.
//
// Members are named after the GL function without its `gl` prefix (gl.DrawElements(...)),
// an exception to the lowerCamel rule so that code reads like the GL reference pages.
//
// Thread rules: the pointers are valid while the context that loaded them lives; call them
// only on the thread where that context is current.
#pragma once

#define GL_GLES_PROTOTYPES 0
#include <GLES3/gl3.h>

#include "platform/error.hpp"

namespace contessa::gl {

// X(type, name): every entry point the renderer uses.
#define CONTESSA_GL_FUNCTIONS(X)                                             \
  X(PFNGLGETSTRINGPROC, GetString)                                           \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                                       \
  X(PFNGLGETERRORPROC, GetError)                                             \
  X(PFNGLVIEWPORTPROC, Viewport)                                             \
  X(PFNGLCLEARCOLORPROC, ClearColor)                                         \
  X(PFNGLCLEARPROC, Clear)                                                   \
  X(PFNGLENABLEPROC, Enable)                                                 \
  X(PFNGLDISABLEPROC, Disable)                                               \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                                           \
  X(PFNGLPOLYGONOFFSETPROC, PolygonOffset)                                   \
  X(PFNGLFINISHPROC, Finish)                                                 \
  X(PFNGLREADPIXELSPROC, ReadPixels)                                         \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                                       \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                                         \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                   \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                                         \
  X(PFNGLBUFFERDATAPROC, BufferData)                                         \
  X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                                   \
  X(PFNGLCOPYBUFFERSUBDATAPROC, CopyBufferSubData)                           \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                               \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                         \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                               \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)               \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                       \
  X(PFNGLCREATESHADERPROC, CreateShader)                                     \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                                     \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                                   \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                                       \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                             \
  X(PFNGLDELETESHADERPROC, DeleteShader)                                     \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                   \
  X(PFNGLATTACHSHADERPROC, AttachShader)                                     \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                                       \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                     \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                           \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                   \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                                         \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                         \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                             \
  X(PFNGLUNIFORM3FPROC, Uniform3f)                                           \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                                           \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                               \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                         \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                               \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)               \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                 \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                             \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                       \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                             \
  X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample) \
  X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)                               \
  X(PFNGLDRAWELEMENTSPROC, DrawElements)

/// The entry points of one context (see the file comment). Plain data.
struct GlApi {
#define CONTESSA_GL_MEMBER(type, name) type name = nullptr;
  CONTESSA_GL_FUNCTIONS(CONTESSA_GL_MEMBER)
#undef CONTESSA_GL_MEMBER
};

/// The backend's lookup: returns the address of a GL function by its full name ("glClear"), or
/// null.
using GetProcAddress = void* (*)(const char* name);

/// Fetches every entry point through `getProc`. Call with the context current (OSMesa and some
/// EGL drivers only resolve then).
/// Errors: Device naming the first function the implementation does not have.
[[nodiscard]] Expected<GlApi> loadGlApi(GetProcAddress getProc);

}  // namespace contessa::gl

// Debug-only GL error check (STYLE.md "GL errors checked by a debug-only macro"): in a build
// with CONTESSA_GL_CHECKS (CMake option of that name; on in Debug builds and in the ASan run of
// scripts/test.sh), reads glGetError after a call and, on an error, logs it with the file and
// line and aborts: a GL error is a bug in this code, never bad input. Compiled out otherwise.
#ifndef CONTESSA_GL_CHECKS
#define CONTESSA_GL_CHECK(api) ((void)0)
#else
#define CONTESSA_GL_CHECK(api) ::contessa::gl::detail::checkGlError((api), __FILE__, __LINE__)
namespace contessa::gl::detail {
void checkGlError(const GlApi& api, const char* file, int line);
}  // namespace contessa::gl::detail
#endif
