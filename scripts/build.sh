#!/usr/bin/env bash
# Configures (once) and builds im3hrl in build/ (Release, fixed ISA; see CMakeLists.txt).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
fi
cmake --build build -j "$(nproc)"
