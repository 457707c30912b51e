// Tests for gl/gl_context: both backends give a real context here (Mesa llvmpipe), and a
// machine without the libraries gets a Device error (exit 3 in the command line) saying why.
#include "gl/gl_context.hpp"

#include <doctest/doctest.h>

#include <cstdlib>
#include <string>

using namespace contessa;

namespace {

// Points a backend's library at a file that does not exist for the life of the guard.
struct MissingLibrary {
  const char* name;
  explicit MissingLibrary(const char* envName) : name(envName) {
    setenv(name, "/nonexistent/libnothing.so", 1);
  }
  ~MissingLibrary() { unsetenv(name); }
  MissingLibrary(const MissingLibrary&) = delete;
  MissingLibrary& operator=(const MissingLibrary&) = delete;
};

}  // namespace

TEST_SUITE("gl") {
  TEST_CASE("EGL gives an OpenGL ES 3 context without a window") {
    auto ctx = gl::openGlContext(gl::GlBackend::Egl);
    REQUIRE_MESSAGE(ctx.has_value(), (ctx ? "" : ctx.error().message));
    const auto& info = (*ctx)->info();
    CHECK(info.backend == gl::GlBackend::Egl);
    CHECK(info.version.find("OpenGL ES 3") != std::string::npos);
    CHECK_FALSE(info.renderer.empty());
    CHECK(gl::describe(info).rfind("EGL: ", 0) == 0);
    GLint maxSamples = 0;
    (*ctx)->gl().GetIntegerv(GL_MAX_SAMPLES, &maxSamples);
    CHECK(maxSamples >= 1);
  }

  TEST_CASE("OSMesa gives a desktop GL 4.3 or later core context") {
    auto ctx = gl::openGlContext(gl::GlBackend::Osmesa);
    REQUIRE_MESSAGE(ctx.has_value(), (ctx ? "" : ctx.error().message));
    const auto& info = (*ctx)->info();
    CHECK(info.backend == gl::GlBackend::Osmesa);
    REQUIRE(info.version.size() >= 3);
    const int major = info.version[0] - '0';
    const int minor = info.version[2] - '0';
    const bool atLeast43 = major > 4 || (major == 4 && minor >= 3);
    CHECK(atLeast43);
  }

  TEST_CASE("Auto picks EGL first and both backends live side by side in one process") {
    auto a = gl::openGlContext();
    REQUIRE(a.has_value());
    CHECK((*a)->info().backend == gl::GlBackend::Egl);
    auto b = gl::openGlContext(gl::GlBackend::Osmesa);
    REQUIRE(b.has_value());
    REQUIRE((*a)->makeCurrent().has_value());
    CHECK(std::string(reinterpret_cast<const char*>((*a)->gl().GetString(GL_VERSION)))
              .find("OpenGL ES") != std::string::npos);
    REQUIRE((*b)->makeCurrent().has_value());
    CHECK(std::string(reinterpret_cast<const char*>((*b)->gl().GetString(GL_VERSION)))
              .find("OpenGL ES") == std::string::npos);
  }

  TEST_CASE("Auto falls back to OSMesa when EGL cannot be loaded") {
    MissingLibrary noEgl("CONTESSA_EGL_LIBRARY");
    auto egl = gl::openGlContext(gl::GlBackend::Egl);
    REQUIRE_FALSE(egl.has_value());
    CHECK(egl.error().code == ErrorCode::Device);
    CHECK(egl.error().message.find("/nonexistent/libnothing.so") != std::string::npos);
    auto any = gl::openGlContext();
    REQUIRE(any.has_value());
    CHECK((*any)->info().backend == gl::GlBackend::Osmesa);
  }

  TEST_CASE("With neither library the error names both backends and is a device error") {
    MissingLibrary noEgl("CONTESSA_EGL_LIBRARY");
    MissingLibrary noOsmesa("CONTESSA_OSMESA_LIBRARY");
    auto ctx = gl::openGlContext();
    REQUIRE_FALSE(ctx.has_value());
    CHECK(ctx.error().code == ErrorCode::Device);
    CHECK(exitCodeFor(ctx.error()) == 3);
    CHECK(ctx.error().message.find("EGL: ") != std::string::npos);
    CHECK(ctx.error().message.find("OSMesa: ") != std::string::npos);
  }

  TEST_CASE("Backend names parse and print") {
    CHECK(gl::parseGlBackend("egl").value() == gl::GlBackend::Egl);
    CHECK(gl::parseGlBackend("osmesa").value() == gl::GlBackend::Osmesa);
    CHECK(gl::parseGlBackend("auto").value() == gl::GlBackend::Auto);
    auto bad = gl::parseGlBackend("vulkan");
    REQUIRE_FALSE(bad.has_value());
    CHECK(bad.error().message.find("vulkan") != std::string::npos);
    CHECK(gl::backendName(gl::GlBackend::Osmesa) == "OSMesa");
  }

}  // TEST_SUITE
