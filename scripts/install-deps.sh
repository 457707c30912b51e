#!/usr/bin/env bash
# Installs, as root with apt-get, the Debian 12 packages contessa's build and tests need —
# only those missing. Idempotent; run by both README quick-start commands and by .ci/run.
set -euo pipefail

packages=(
  g++ cmake make pkg-config   # toolchain (C++23 via g++ 12)
  doctest-dev                 # tests
  valgrind                    # tests: memcheck of the segmentation path
  clang-format-14             # tests: the code is as .clang-format lays it out (STYLE.md)
  nlohmann-json3-dev          # contour stack (.json) reader/writer
  libpolyclipping-dev         # Clipper: polygon overlap for slice correspondence
  libcgal-dev                 # CGAL (header-only; brings GMP, MPFR): the staircase's constrained triangulation
  libdcmtk-dev                # DCMTK: DICOM RT structure set reader
  zlib1g-dev                  # zlib: compressed PLUS sequence files
  libopencv-imgproc-dev libopencv-imgcodecs-dev  # OpenCV: segmentation, image files
  libegl-dev libgles-dev      # EGL + OpenGL ES 3 headers (gl/; the libraries are dlopen'ed)
  libegl-mesa0 libgl1-mesa-dri  # Mesa's EGL vendor and llvmpipe: real GLES 3.2 without a GPU
  libosmesa6-dev              # OSMesa: the off-screen GL fallback backend
  libmeshoptimizer-dev        # meshoptimizer: vertex-cache order for the strips-vs-list comparison
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "install-deps: need root (or sudo) to install: ${missing[*]}" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
