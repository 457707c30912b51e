// contessa::gl — the two GlContext implementations (gl_context.hpp says how each opens).
#pragma once

#include <memory>

#include "gl/gl_context.hpp"

namespace contessa::gl::detail {

/// An EGL + OpenGL ES 3 context. Errors: Device saying which step failed.
[[nodiscard]] Expected<std::unique_ptr<GlContext>> openEglContext();

/// An OSMesa desktop GL 4.3+ core context. Errors: Device saying which step failed, or
/// Unsupported when this build has no OSMesa (CONTESSA_WITH_OSMESA off).
[[nodiscard]] Expected<std::unique_ptr<GlContext>> openOsmesaContext();

/// Reads vendor, renderer and version of the current context.
[[nodiscard]] GlContextInfo queryInfo(const GlApi& api, GlBackend backend);

/// The library to dlopen: the environment variable `envName` if set and not empty, else
/// `fallback`.
[[nodiscard]] const char* libraryName(const char* envName, const char* fallback);

}  // namespace contessa::gl::detail
