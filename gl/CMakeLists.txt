# contessa::gl — GlContext (EGL surfaceless/pbuffer, OSMesa fallback, both opened at run time),
# MeshRenderer, camera, PNG snapshots, vertex-cache ordering. Depends on platform and recon's
# mesh types only (DESIGN.md).
file(GLOB _gl_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/detail/*.cpp)
add_library(contessa_gl STATIC ${_gl_sources})
add_library(contessa::gl ALIAS contessa_gl)
set_target_properties(contessa_gl PROPERTIES EXPORT_NAME gl)  # find_package(contessa) gives contessa::gl
# Headers only at build time: EGL and GLES 3 (libegl-dev, libgles-dev) and OSMesa
# (libosmesa6-dev); the libraries themselves are dlopen'ed (gl_context.hpp), so nothing links
# libEGL, libGLESv2 or libOSMesa.
find_path(CONTESSA_EGL_INCLUDE_DIR EGL/egl.h REQUIRED)
find_path(CONTESSA_GLES3_INCLUDE_DIR GLES3/gl3.h REQUIRED)
find_path(CONTESSA_OSMESA_INCLUDE_DIR GL/osmesa.h)
if(CONTESSA_WITH_OSMESA AND NOT CONTESSA_OSMESA_INCLUDE_DIR)
  message(FATAL_ERROR "CONTESSA_WITH_OSMESA is on but GL/osmesa.h is missing (apt-get install libosmesa6-dev)")
endif()
if(CONTESSA_GL_CHECKS OR CMAKE_BUILD_TYPE STREQUAL "Debug")
  target_compile_definitions(contessa_gl PUBLIC CONTESSA_GL_CHECKS=1)
endif()
if(CONTESSA_WITH_OSMESA)
  target_compile_definitions(contessa_gl PRIVATE CONTESSA_WITH_OSMESA=1)
endif()
find_package(meshoptimizer REQUIRED CONFIG)
target_include_directories(contessa_gl SYSTEM PUBLIC ${CONTESSA_GLES3_INCLUDE_DIR}
                           PRIVATE ${CONTESSA_EGL_INCLUDE_DIR} ${CONTESSA_OPENCV_INCLUDE_DIR})
target_link_libraries(contessa_gl PUBLIC contessa::recon
                      PRIVATE meshoptimizer::meshoptimizer ${CMAKE_DL_LIBS}
                      ${CONTESSA_OPENCV_imgcodecs} ${CONTESSA_OPENCV_core})
contessa_setup_target(contessa_gl)
