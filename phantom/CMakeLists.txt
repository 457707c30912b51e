# contessa::phantom — simulated B-mode stepper sweeps through analytic shapes, with the exact
# ground-truth contours of every frame. Depends on acquire (Frame, FrameSource) and recon
# (shapes, contours).
file(GLOB _phantom_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(_phantom_sources)
  add_library(contessa_phantom STATIC ${_phantom_sources})
  add_library(contessa::phantom ALIAS contessa_phantom)
  target_link_libraries(contessa_phantom PUBLIC contessa::acquire contessa::recon)
  contessa_setup_target(contessa_phantom)
endif()
