# contessa::recon — geometry, contour stacks, tessellation, tiling, caps, SurfaceBuilder,
# StripMesh, mesh I/O and metrics. Depends on platform only (never V4L2, libusb or EGL).
file(GLOB _recon_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/detail/*.cpp)
add_library(contessa_recon STATIC ${_recon_sources})
add_library(contessa::recon ALIAS contessa_recon)
set_target_properties(contessa_recon PROPERTIES EXPORT_NAME recon)  # find_package(contessa) gives contessa::recon
# Clipper (polygon clipping: correspond, region_overlap, slice_median) stays PRIVATE: no Clipper type in a public header.
find_package(PkgConfig REQUIRED)
pkg_check_modules(POLYCLIPPING REQUIRED IMPORTED_TARGET polyclipping)
# DCMTK (RTSTRUCT reader, rtstruct_io.cpp) stays PRIVATE too: no DCMTK type in a public header.
find_package(DCMTK REQUIRED CONFIG)
# CGAL (header-only: the constrained triangulations of staircase.cpp and detail/polygon_cdt.cpp) stays PRIVATE too: no CGAL type
# in a public header. Its exact predicates need GMP and MPFR, and -frounding-math on the file
# that includes it (what the CGAL::CGAL target would add to every file of the library).
find_path(CONTESSA_CGAL_INCLUDE_DIR CGAL/Constrained_triangulation_plus_2.h REQUIRED)
find_library(CONTESSA_GMP gmp REQUIRED)
find_library(CONTESSA_MPFR mpfr REQUIRED)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/staircase.cpp ${CMAKE_CURRENT_SOURCE_DIR}/detail/polygon_cdt.cpp
                            PROPERTIES COMPILE_OPTIONS -frounding-math)
# OpenCV (segment*.cpp only, STYLE.md) stays PRIVATE as well. Debian's per-module -dev
# packages (imgproc, imgcodecs) ship no CMake config or .pc file (only the libopencv-dev
# meta package does, with 20 modules and VTK): find the headers and libraries directly.
find_path(CONTESSA_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(_m core imgproc imgcodecs)
  find_library(CONTESSA_OPENCV_${_m} opencv_${_m} REQUIRED)
endforeach()
target_include_directories(contessa_recon SYSTEM PRIVATE ${CONTESSA_OPENCV_INCLUDE_DIR})
target_link_libraries(contessa_recon PUBLIC contessa::platform
                      PRIVATE nlohmann_json::nlohmann_json PkgConfig::POLYCLIPPING DCMTK::dcmdata DCMTK::ofstd ${CONTESSA_MPFR} ${CONTESSA_GMP}
                      ${CONTESSA_OPENCV_imgcodecs} ${CONTESSA_OPENCV_imgproc} ${CONTESSA_OPENCV_core})
contessa_setup_target(contessa_recon)
