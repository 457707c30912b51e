# One doctest executable per folder, every TEST_CASE registered with ctest.
find_package(doctest REQUIRED)
include(doctest)

add_library(contessa_test_main STATIC test_main.cpp)
target_link_libraries(contessa_test_main PUBLIC doctest::doctest)

# Shared test helpers (analytic shapes, data paths).
file(GLOB _support_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(contessa_test_support STATIC ${_support_sources})
target_include_directories(contessa_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(contessa_test_support PUBLIC contessa::recon)
target_compile_definitions(contessa_test_support PUBLIC
  CONTESSA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CONTESSA_BINARY_DIR="${PROJECT_BINARY_DIR}")
contessa_setup_target(contessa_test_support)

function(contessa_add_test_folder folder)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  if(NOT _srcs)
    return()
  endif()
  set(_exe contessa_${folder}_tests)
  add_executable(${_exe} ${_srcs})
  target_link_libraries(${_exe} PRIVATE contessa_test_main contessa_test_support ${ARGN})
  contessa_setup_target(${_exe})
  doctest_discover_tests(${_exe} TEST_PREFIX "${folder}: " WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
endfunction()

contessa_add_test_folder(platform contessa::platform)
contessa_add_test_folder(acquire contessa::acquire)
contessa_add_test_folder(recon contessa::recon)
if(TARGET contessa_phantom)
  contessa_add_test_folder(phantom contessa::phantom contessa::acquire)
endif()
find_package(ZLIB REQUIRED)  # the liver label volume (.inr.gz) in tests/apps
contessa_add_test_folder(apps contessa::acquire contessa::recon nlohmann_json::nlohmann_json ZLIB::ZLIB)
if(TARGET contessa_apps_tests)
  add_dependencies(contessa_apps_tests contessa)
endif()
if(TARGET contessa_gl)
  contessa_add_test_folder(gl contessa::gl)
endif()
contessa_add_test_folder(fuzz contessa::acquire contessa::recon)
if(TARGET contessa_fuzz_tests)
  add_dependencies(contessa_fuzz_tests contessa)
endif()
