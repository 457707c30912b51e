add_library(contessa_platform STATIC error.cpp log.cpp)
add_library(contessa::platform ALIAS contessa_platform)
set_target_properties(contessa_platform PROPERTIES EXPORT_NAME platform)  # find_package(contessa) gives contessa::platform
target_include_directories(contessa_platform PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/contessa>)
contessa_setup_target(contessa_platform)
