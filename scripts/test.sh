#!/usr/bin/env bash
# Command (2): install, build, run every test.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
ctest --test-dir build --output-on-failure -j "$(nproc)"
# The analysis code (statistics, figures) against hand-computed cases.
/usr/bin/python3 -m pytest -q tests/analysis
