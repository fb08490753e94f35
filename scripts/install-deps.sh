#!/usr/bin/env bash
# Installs every Debian (bookworm) package surfeltex needs to build, test and run.
# Idempotent: packages already present are left alone. Run as root (or with sudo).
#   scripts/install-deps.sh           build + test + run dependencies
#   scripts/install-deps.sh --bench   also the optional comparison libraries (OpenVDB)
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git python3   # python3: scripts/include-graph.py (a test)
  time                                 # /usr/bin/time: peak memory in scripts/bench-sfl2text.sh and the hostile corpus
  clang libclang-rt-14-dev             # fuzzer and sanitizer runtime
  libgtest-dev libgmock-dev libbenchmark-dev
  libglm-dev libnanoflann-dev libomp-dev
  libcli11-dev nlohmann-json3-dev libfmt-dev
  libopenimageio-dev openimageio-tools
  libqhull-dev libassimp-dev libeigen3-dev
  qtbase5-dev libqt5opengl5-dev qtbase5-dev-tools
  libgl1-mesa-dev libgl1-mesa-dri xvfb xauth
  pybind11-dev python3-dev python3-numpy python3-pytest   # the Python module and its tests
)
if [[ "${1:-}" == "--bench" ]]; then
  packages+=(libopenvdb-dev libtbb-dev libboost-iostreams-dev)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
