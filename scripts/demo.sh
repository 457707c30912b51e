#!/usr/bin/env bash
# Quick start 1: installs what is missing, builds (Release) and runs the main job on the
# bundled data: the bladder of a planning system's structure set → a closed strip surface
# in out/, with its statistics printed and written to out/bladder-stats.json; then the
# bundled ultrasound sweep (a phantom recording) → contours (out/sweep-contours.json) → a
# surface (out/sweep.vtk); both surfaces rendered off-screen with their contours
# (out/bladder.png, out/sweep.png: the pictures in the README's docs/).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target contessa
build/bin/contessa recon fixtures/eclipse_bladder.json -o out/bladder.vtk \
  --stats-json out/bladder-stats.json --repeat 20
build/bin/contessa segment fixtures/phantom_prostate_16.igs.mha -o out/sweep-contours.json
build/bin/contessa recon out/sweep-contours.json -o out/sweep.vtk --stats-json out/sweep-stats.json
build/bin/contessa render out/bladder.vtk -o out/bladder.png --contours fixtures/eclipse_bladder.json --size 640x480
build/bin/contessa render out/sweep.vtk -o out/sweep.png --contours out/sweep-contours.json --size 640x480
