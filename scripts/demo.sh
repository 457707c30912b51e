#!/usr/bin/env bash
# Quick start 1: installs what is missing, builds (Release) and runs the main job on the
# bundled data: the bladder of a planning system's structure set → a closed strip surface
# in out/, with its statistics printed and written to out/bladder-stats.json.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target contessa
build/bin/contessa recon fixtures/eclipse_bladder.json -o out/bladder.vtk \
  --stats-json out/bladder-stats.json --repeat 20
