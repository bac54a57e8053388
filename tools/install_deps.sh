#!/usr/bin/env bash
# Installs the Debian packages silodem needs (as root), only those that are missing.
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libfmt-dev libtoml11-dev libcli11-dev libeigen3-dev libhdf5-dev
  librandom123-dev libxxhash-dev libgtest-dev libgmock-dev libbenchmark-dev nlohmann-json3-dev
  lammps hyperfine
  python3 python3-numpy python3-h5py python3-matplotlib python3-scipy
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install_deps: installing ${missing[*]}"
sudo_cmd=""
[ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo_cmd apt-get update
$sudo_cmd apt-get install -y --no-install-recommends "${missing[@]}"
