#!/usr/bin/env bash
# Command (1): install, build, run the default experiment, draw its figures.
#   results/quick.h5 and results/quick/*.png
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
# --reuse: a rerun with nothing changed (same commit, clean checkout, same spec) keeps the file.
build/im3hrl run experiments/quick.toml --out results/quick.h5 --force --reuse
/usr/bin/python3 analysis/plot_results.py results/quick.h5 --out results/quick
build/im3hrl inspect results/quick.h5
