#!/usr/bin/env bash
# Installs semap's build and test dependencies from Debian 12 packages.
# Runs apt-get as root (directly, or through sudo); does nothing when all
# packages are already installed.
set -euo pipefail

packages=(
  build-essential cmake pkg-config ccache
  libpcl-dev libeigen3-dev libopencv-dev libflann-dev
  libboost-program-options-dev nlohmann-json3-dev zlib1g-dev libspng-dev libturbojpeg0-dev
  libgtest-dev libbenchmark-dev libceres-dev
  # semap batch's tests run GNU parallel and a one-node Slurm cluster; the experiments plot with gnuplot
  parallel slurm-wlm gnuplot-nox
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

as_root=()
if [ "$(id -u)" -ne 0 ]; then as_root=(sudo); fi
echo "install-deps: installing ${missing[*]}"
"${as_root[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
