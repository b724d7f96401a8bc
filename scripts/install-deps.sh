#!/usr/bin/env bash
# Installs what im3hrl needs from Debian 12's archive; skips everything already present.
set -euo pipefail

packages=(
  cmake g++ make git pkg-config
  libeigen3-dev libsimbody-dev libhdf5-dev hdf5-tools
  libtomlplusplus-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libdnnl-dev ocl-icd-opencl-dev  # dnnl-config.cmake needs OpenCL (only a Recommends)
  libopenmpi-dev openmpi-bin
  zlib1g-dev
  python3-h5py python3-matplotlib python3-numpy python3-scipy python3-pytest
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
if [ "$(id -u)" -ne 0 ]; then
  echo "missing packages: ${missing[*]} (run as root, or install them)" >&2
  exit 1
fi
echo "installing: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
