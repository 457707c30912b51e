# contessa::acquire — frames, frame sources (replayed PLUS sequence files; V4L2 and USB to
# come), and the crash-safe sequence writer. Depends on platform only; zlib for compressed
# sequence files.
file(GLOB _acquire_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/detail/*.cpp)
add_library(contessa_acquire STATIC ${_acquire_sources})
add_library(contessa::acquire ALIAS contessa_acquire)
set_target_properties(contessa_acquire PROPERTIES EXPORT_NAME acquire)  # find_package(contessa) gives contessa::acquire
find_package(ZLIB REQUIRED)
target_link_libraries(contessa_acquire PUBLIC contessa::platform PRIVATE ZLIB::ZLIB)
contessa_setup_target(contessa_acquire)
