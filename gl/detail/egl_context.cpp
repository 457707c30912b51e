// contessa::gl — the EGL backend: an OpenGL ES 3 context without a window (gl_context.hpp).
//
// Order of displays: Mesa's surfaceless platform, then the EGL device platform (first device),
// then the default display. A context needs no config where EGL_KHR_no_config_context is
// offered (Mesa); otherwise an ES3 pbuffer config. It is made current without a surface where
// EGL_KHR_surfaceless_context is offered, else on a 1x1 pbuffer.
//
// The EGLDisplay is initialised once and never terminated: EGL returns the same display for
// the same platform and device, so terminating it in one context's destructor would pull it
// from under every other context of the process. The library handle is kept for the same
// reason (Mesa's drivers are not safe to unload).
#include <dlfcn.h>

#define EGL_EGL_PROTOTYPES 0
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstring>
#include <string>

#include "gl/detail/backends.hpp"

namespace contessa::gl::detail {
namespace {

bool hasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
    const bool startOk = p == list || p[-1] == ' ';
    const bool endOk = p[n] == ' ' || p[n] == '\0';
    if (startOk && endOk) return true;
  }
  return false;
}

struct Egl {
  PFNEGLGETPROCADDRESSPROC getProcAddress = nullptr;
  PFNEGLGETERRORPROC getError = nullptr;
  PFNEGLQUERYSTRINGPROC queryString = nullptr;
  PFNEGLGETDISPLAYPROC getDisplay = nullptr;
  PFNEGLGETPLATFORMDISPLAYEXTPROC getPlatformDisplay = nullptr;
  PFNEGLQUERYDEVICESEXTPROC queryDevices = nullptr;
  PFNEGLINITIALIZEPROC initialize = nullptr;
  PFNEGLBINDAPIPROC bindApi = nullptr;
  PFNEGLCHOOSECONFIGPROC chooseConfig = nullptr;
  PFNEGLCREATECONTEXTPROC createContext = nullptr;
  PFNEGLDESTROYCONTEXTPROC destroyContext = nullptr;
  PFNEGLCREATEPBUFFERSURFACEPROC createPbuffer = nullptr;
  PFNEGLDESTROYSURFACEPROC destroySurface = nullptr;
  PFNEGLMAKECURRENTPROC makeCurrent = nullptr;
};

std::string eglErrorText(const Egl& egl) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "EGL error 0x%04X", static_cast<unsigned>(egl.getError()));
  return buf;
}

class EglContext final : public LoadedContext {
 public:
  EglContext(Egl egl, EGLDisplay display, EGLContext context, EGLSurface surface)
      : egl_(egl), display_(display), context_(context), surface_(surface) {}
  ~EglContext() override {
    if (egl_.makeCurrent != nullptr) {
      egl_.makeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    }
    if (surface_ != EGL_NO_SURFACE) egl_.destroySurface(display_, surface_);
    if (context_ != EGL_NO_CONTEXT) egl_.destroyContext(display_, context_);
  }
  [[nodiscard]] Expected<void> makeCurrent() override {
    // Release first: libglvnd skips the driver when its own record says this context is
    // already current, but an OSMesa context made current since (it shares Mesa's dispatch,
    // libglapi) would then keep receiving the calls.
    egl_.makeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (egl_.makeCurrent(display_, surface_, surface_, context_) != EGL_TRUE) {
      return fail(ErrorCode::Device, "eglMakeCurrent failed: " + eglErrorText(egl_));
    }
    return {};
  }
  [[nodiscard]] Expected<void> load() {
    return loadApi(reinterpret_cast<GetProcAddress>(egl_.getProcAddress), GlBackend::Egl);
  }

 private:
  Egl egl_;
  EGLDisplay display_;
  EGLContext context_;
  EGLSurface surface_;
};

// EGL 1.5's core functions are exported by libEGL; extensions come from eglGetProcAddress.
Expected<Egl> loadEgl() {
  auto opened = openLibrary("CONTESSA_EGL_LIBRARY", "libEGL.so.1");
  if (!opened) return std::unexpected(opened.error());
  void* lib = opened->handle;
  Egl egl;
  bool ok = true;
  auto sym = [&](auto& fn, const char* symbol) {
    fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(lib, symbol));
    ok = ok && fn != nullptr;
  };
  sym(egl.getProcAddress, "eglGetProcAddress");
  sym(egl.getError, "eglGetError");
  sym(egl.queryString, "eglQueryString");
  sym(egl.getDisplay, "eglGetDisplay");
  sym(egl.initialize, "eglInitialize");
  sym(egl.bindApi, "eglBindAPI");
  sym(egl.chooseConfig, "eglChooseConfig");
  sym(egl.createContext, "eglCreateContext");
  sym(egl.destroyContext, "eglDestroyContext");
  sym(egl.createPbuffer, "eglCreatePbufferSurface");
  sym(egl.destroySurface, "eglDestroySurface");
  sym(egl.makeCurrent, "eglMakeCurrent");
  if (!ok) return fail(ErrorCode::Device, opened->name + " lacks EGL 1.4 core functions");
  egl.getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      egl.getProcAddress("eglGetPlatformDisplayEXT"));
  egl.queryDevices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(egl.getProcAddress("eglQueryDevicesEXT"));
  return egl;
}

Expected<EGLDisplay> openDisplay(const Egl& egl) {
  const char* clientExt = egl.queryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  std::string tried;
  auto tryInit = [&](EGLDisplay d, const char* what) -> bool {
    if (d == EGL_NO_DISPLAY) return false;
    EGLint major = 0, minor = 0;
    if (egl.initialize(d, &major, &minor) == EGL_TRUE) return true;
    tried += std::string(tried.empty() ? "" : ", ") + what + ": " + eglErrorText(egl);
    return false;
  };
  if (egl.getPlatformDisplay != nullptr &&
      hasExtension(clientExt, "EGL_MESA_platform_surfaceless")) {
    EGLDisplay d =
        egl.getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (tryInit(d, "surfaceless")) return d;
  }
  if (egl.getPlatformDisplay != nullptr && egl.queryDevices != nullptr &&
      hasExtension(clientExt, "EGL_EXT_platform_device")) {
    EGLDeviceEXT devices[8];
    EGLint count = 0;
    if (egl.queryDevices(8, devices, &count) == EGL_TRUE && count > 0) {
      EGLDisplay d = egl.getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devices[0], nullptr);
      if (tryInit(d, "device")) return d;
    }
  }
  EGLDisplay d = egl.getDisplay(EGL_DEFAULT_DISPLAY);
  if (tryInit(d, "default display")) return d;
  return fail(ErrorCode::Device,
              "no EGL display" + (tried.empty() ? std::string() : " (" + tried + ")"));
}

}  // namespace

Expected<std::unique_ptr<GlContext>> openEglContext() {
  auto egl = loadEgl();
  if (!egl) return std::unexpected(egl.error());
  auto display = openDisplay(*egl);
  if (!display) return std::unexpected(display.error());
  const EGLDisplay dpy = *display;
  if (egl->bindApi(EGL_OPENGL_ES_API) != EGL_TRUE) {
    return fail(ErrorCode::Device, "eglBindAPI(OpenGL ES) failed: " + eglErrorText(*egl));
  }
  const char* ext = egl->queryString(dpy, EGL_EXTENSIONS);
  const bool surfaceless = hasExtension(ext, "EGL_KHR_surfaceless_context");
  const bool configless = hasExtension(ext, "EGL_KHR_no_config_context") ||
                          hasExtension(ext, "EGL_MESA_configless_context");
  EGLConfig config = nullptr;  // EGL_NO_CONFIG_KHR
  if (!surfaceless || !configless) {
    // A pbuffer config only when there will be a pbuffer (no surfaceless contexts).
    const EGLint attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT, EGL_SURFACE_TYPE,
                              surfaceless ? EGL_DONT_CARE : EGL_PBUFFER_BIT, EGL_NONE};
    EGLint count = 0;
    if (egl->chooseConfig(dpy, attribs, &config, 1, &count) != EGL_TRUE || count < 1) {
      return fail(ErrorCode::Device, std::string("no EGL config for OpenGL ES 3") +
                                         (surfaceless ? "" : " with a pbuffer"));
    }
  }
  const EGLint contextAttribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 0,
                                   EGL_NONE};
  EGLContext context = egl->createContext(dpy, config, EGL_NO_CONTEXT, contextAttribs);
  if (context == EGL_NO_CONTEXT) {
    return fail(ErrorCode::Device, "eglCreateContext(OpenGL ES 3) failed: " + eglErrorText(*egl));
  }
  EGLSurface surface = EGL_NO_SURFACE;
  if (!surfaceless) {
    const EGLint pb[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
    surface = egl->createPbuffer(dpy, config, pb);
    if (surface == EGL_NO_SURFACE) {
      egl->destroyContext(dpy, context);
      return fail(ErrorCode::Device, "eglCreatePbufferSurface failed: " + eglErrorText(*egl));
    }
  }
  auto ctx = std::make_unique<EglContext>(*egl, dpy, context, surface);
  if (auto current = ctx->makeCurrent(); !current) return std::unexpected(current.error());
  if (auto loaded = ctx->load(); !loaded) return std::unexpected(loaded.error());
  return std::unique_ptr<GlContext>(std::move(ctx));
}

}  // namespace contessa::gl::detail
