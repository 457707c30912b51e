cmake_minimum_required(VERSION 3.25)
project(contessa VERSION 0.1.0 LANGUAGES CXX)

# Options (STYLE.md: prefixed CONTESSA_).
set(_contessa_top OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(_contessa_top ON)
endif()
option(CONTESSA_BUILD_TESTS "Build the doctest suite" ${_contessa_top})
option(CONTESSA_BUILD_BENCH "Build the benchmarks in bench/" ${_contessa_top})
option(CONTESSA_WITH_OSMESA "Build the OSMesa rendering backend (needs GL/osmesa.h)" ON)
option(CONTESSA_GL_CHECKS "Check glGetError after GL calls and abort on one (on in Debug builds)" OFF)
option(CONTESSA_WERROR "Treat warnings as errors (CI turns this on)" OFF)
set(CONTESSA_SANITIZE "" CACHE STRING "Sanitizers: '', 'address,undefined' or 'thread'")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(cmake/contessa_warnings.cmake)
find_package(nlohmann_json 3.10 REQUIRED)

add_subdirectory(platform)
add_subdirectory(acquire)
add_subdirectory(recon)
add_subdirectory(phantom)
add_subdirectory(gl)
add_subdirectory(apps)
if(CONTESSA_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(CONTESSA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# find_package(contessa) for an embedding application.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS contessa_platform contessa_acquire contessa_recon contessa_gl EXPORT contessaTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY platform acquire recon gl DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/contessa
        FILES_MATCHING PATTERN "*.hpp")
install(EXPORT contessaTargets NAMESPACE contessa:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/contessa)
configure_package_config_file(cmake/contessaConfig.cmake.in
  ${PROJECT_BINARY_DIR}/contessaConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/contessa)
install(FILES ${PROJECT_BINARY_DIR}/contessaConfig.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/contessa)
install(TARGETS contessa RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
