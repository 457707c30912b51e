#!/usr/bin/env bash
# Quick start 2 (and CI): installs what is missing, then builds and runs the whole suite:
#   0. every tracked .cpp / .hpp as .clang-format lays it out (clang-format 14);
#   1. Release, warnings as errors, every test;
#   1b. valgrind memcheck of the segmentation path (uninitialised reads);
#   2. ASan + UBSan (at -O1 -g1, GL errors fatal), every test;
#   3. TSan over the threaded folders' tests (platform/ today; pipeline/ when it exists).
# Usage: scripts/test.sh [--release-only]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
jobs="$(nproc)"

echo "== clang-format"
find . -path './build*' -prune -o -path './.git' -prune -o \( -name '*.cpp' -o -name '*.hpp' \) -print0 |
  xargs -0 clang-format-14 --dry-run --Werror

echo "== Release (-Werror)"
cmake -S . -B build-test -DCMAKE_BUILD_TYPE=Release -DCONTESSA_WERROR=ON >/dev/null
cmake --build build-test -j"$jobs"
(cd build-test && ctest --output-on-failure -j"$jobs")

if [ "${1:-}" = "--release-only" ]; then exit 0; fi

# Uninitialised reads are invisible to ASan: the segmentation path (OpenCV buffers reused frame
# to frame) runs once under valgrind's memcheck on the bundled sweep.
echo "== valgrind memcheck (contessa segment on the bundled sweep)"
valgrind --quiet --error-exitcode=1 --errors-for-leak-kinds=none \
  build-test/bin/contessa segment fixtures/phantom_prostate_16.igs.mha -o build-test/valgrind-sweep.json --quiet

# The sanitizer builds compile at -O1 with line tables only (-g1): ASan's recommended level,
# and half the compile time of -O2 -g (38 -> 16 s for the largest test file; the suite runs
# about a fifth slower under it), which keeps CI under its 20 minutes on 2 cores.
sanitizer_flags="-O1 -g1 -DNDEBUG"
echo "== ASan + UBSan"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCONTESSA_WERROR=ON \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=$sanitizer_flags" \
  -DCONTESSA_SANITIZE=address,undefined -DCONTESSA_GL_CHECKS=ON -DCONTESSA_BUILD_BENCH=OFF >/dev/null
cmake --build build-asan -j"$jobs"
(cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  LSAN_OPTIONS="suppressions=$PWD/../tests/lsan.supp" ctest --output-on-failure -j"$jobs")

echo "== TSan (threaded folders)"
cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCONTESSA_WERROR=ON \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=$sanitizer_flags" \
  -DCONTESSA_SANITIZE=thread -DCONTESSA_BUILD_BENCH=OFF >/dev/null
cmake --build build-tsan -j"$jobs" --target contessa_platform_tests
(cd build-tsan && ctest --output-on-failure -j"$jobs" -R '^platform:')
