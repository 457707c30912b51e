// contessa::gl — the two GlContext implementations (gl_context.hpp says how each opens).
#pragma once

#include <memory>
#include <string>

#include "gl/gl_context.hpp"

namespace contessa::gl::detail {

/// An EGL + OpenGL ES 3 context. Errors: Device saying which step failed.
[[nodiscard]] Expected<std::unique_ptr<GlContext>> openEglContext();

/// An OSMesa desktop GL 4.3+ core context. Errors: Device saying which step failed, or
/// Unsupported when this build has no OSMesa (CONTESSA_WITH_OSMESA off).
[[nodiscard]] Expected<std::unique_ptr<GlContext>> openOsmesaContext();

/// What both backends share: the entry points and the info, filled once the context is
/// current (loadApi). The backends implement makeCurrent and own their EGL/OSMesa handles.
class LoadedContext : public GlContext {
 public:
  [[nodiscard]] const GlContextInfo& info() const override { return info_; }
  [[nodiscard]] const GlApi& gl() const override { return api_; }

 protected:
  /// Fetches the entry points through `getProc` and reads vendor, renderer and version;
  /// call with this context current. Errors: Device naming a missing entry point.
  [[nodiscard]] Expected<void> loadApi(GetProcAddress getProc, GlBackend backend);

 private:
  GlApi api_;
  GlContextInfo info_;
};

/// A library opened with dlopen (never closed: Mesa is not safe to unload).
struct Library {
  void* handle = nullptr;
  std::string name;  ///< the file asked for, for messages
};

/// Opens the library named by the environment variable `envName` if set and not empty, else
/// `fallback`. Errors: Device "cannot load NAME (dlerror's reason)".
[[nodiscard]] Expected<Library> openLibrary(const char* envName, const char* fallback);

}  // namespace contessa::gl::detail
