#!/usr/bin/env bash
# The references of the benchmarks (never needed by the engine or its tests): MuJoCo 2.2.2 for
# `im3hrl bench env`, libtorch 1.13 on OpenBLAS for `im3hrl bench nn`. Re-run scripts/build.sh
# afterwards so that build/fetch_mujoco_bench and build/tests/bench/torch_nn_bench exist.
set -euo pipefail
packages=(libmujoco-dev libtorch-dev libopenblas0-openmp)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
