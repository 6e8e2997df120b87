#!/usr/bin/env bash
# Installs the Debian 12 packages gbm needs, non-interactively. Idempotent: packages that are
# already installed are skipped, and nothing is done when everything is present.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libtbb-dev libcgal-dev libgmp-dev libmpfr-dev libboost-dev
  libhdf5-dev hdf5-tools catch2 libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  libbenchmark-dev libmetis-dev
  python3-matplotlib python3-h5py python3-numpy
  chromium clang-format
)
# Optional, each with its test that runs where it is installed (and is skipped, visibly, where it
# is not): `--with-paraview` adds ParaView (pvpython), whose XDMF reader opens a snapshot;
# `--with-slurm` adds Slurm and munge, for the job arrays on a local one-node cluster
# (scripts/slurm-local.sh, docs/slurm.md); `--with-mpi` adds Open MPI, for one model across
# processes (the build's GBM_MPI option finds it; docs/scaling.md).
for option in "$@"; do
  case "$option" in
    --with-paraview) packages+=(paraview python3-paraview) ;;
    --with-slurm) packages+=(slurm-wlm slurm-client munge) ;;
    --with-mpi) packages+=(libopenmpi-dev openmpi-bin) ;;
    *)
      echo "setup: unknown option $option (--with-paraview, --with-slurm, --with-mpi)" >&2
      exit 2
      ;;
  esac
done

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
