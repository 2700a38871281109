#!/usr/bin/env bash
# Installs the Debian packages Blot needs to build and test, only those missing.
# Idempotent: a second run installs nothing. Run as root (or with sudo available).
set -euo pipefail

# Packages the current build uses. Later modules add theirs here (Embree, OpenVDB, GLFW, ...).
packages=(
  build-essential cmake ninja-build pkg-config ccache
  libtbb-dev libeigen3-dev libcli11-dev
  libopenvdb-dev libboost-iostreams-dev   # VDB export (OpenVDB's CMake module needs Boost iostreams)
  libembree-dev libpng-dev   # ray-traced rendering (Embree 3) and PNG output
  libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev   # libFuzzer target and its bounded run
  libglfw3-dev libgl-dev libglm-dev libimgui-dev fonts-dejavu-core   # the interactive modeler
  xvfb xauth   # the modeler's tests run in a virtual X display (xvfb-run)
  python3-dev pybind11-dev python3-numpy   # the Python module and .py scenes (Debian's /usr/bin/python3)
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
