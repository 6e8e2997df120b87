#!/usr/bin/env bash
# Installs the Debian 12 packages gbm needs, non-interactively. Idempotent: packages that are
# already installed are skipped, and nothing is done when everything is present.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libtbb-dev libcgal-dev libgmp-dev libmpfr-dev libboost-dev
  libhdf5-dev hdf5-tools catch2 libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  libbenchmark-dev
  python3-matplotlib python3-h5py python3-numpy
  chromium clang-format
)
# ParaView (pvpython) is optional: the test that opens a snapshot with its XDMF reader runs where
# it is installed. `bash scripts/setup.sh --with-paraview` adds it.
if [ "${1:-}" = "--with-paraview" ]; then packages+=(paraview python3-paraview); fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "setup: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
