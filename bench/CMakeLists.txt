# Benchmarks: Release builds, ratios measured side by side in one run (STYLE.md).
# With Debian's VTK installed (libvtk9-dev), VTK's marching cubes and voxel-contour filter run
# on the same stacks for comparison; without it those columns are skipped.
find_package(VTK 9 QUIET COMPONENTS FiltersCore FiltersGeneral CommonDataModel CommonCore)
add_executable(contessa_bench bench_main.cpp)
target_link_libraries(contessa_bench PRIVATE contessa::recon)
target_include_directories(contessa_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(contessa_bench PRIVATE CONTESSA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
contessa_setup_target(contessa_bench)
if(VTK_FOUND)
  target_sources(contessa_bench PRIVATE vtk_peers.cpp)
  target_compile_definitions(contessa_bench PRIVATE CONTESSA_HAVE_VTK=1)
  target_link_libraries(contessa_bench PRIVATE ${VTK_LIBRARIES})
  message(STATUS "contessa bench: VTK ${VTK_VERSION} found, peers enabled")
endif()

# The input side: sequence reading/recording throughput and phantom frames.
add_executable(contessa_bench_acquire acquire_bench.cpp)
target_link_libraries(contessa_bench_acquire PRIVATE contessa::phantom contessa::acquire)
target_include_directories(contessa_bench_acquire PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(contessa_bench_acquire PRIVATE CONTESSA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
contessa_setup_target(contessa_bench_acquire)

# Segmentation on real ultrasound with expert masks (HC18, usgra) and its time per frame.
add_executable(contessa_segment_bench segment_bench.cpp)
target_link_libraries(contessa_segment_bench PRIVATE contessa::recon)
target_include_directories(contessa_segment_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(contessa_segment_bench PRIVATE CONTESSA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
contessa_setup_target(contessa_segment_bench)

# Rendering: strips vs cache-ordered list from 1k to 1M triangles, and append + redraw per slice.
add_executable(contessa_render_bench render_bench.cpp)
target_link_libraries(contessa_render_bench PRIVATE contessa::gl contessa::recon)
target_include_directories(contessa_render_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(contessa_render_bench PRIVATE CONTESSA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
contessa_setup_target(contessa_render_bench)
