#!/usr/bin/env bash
# Installs, with apt-get, every Debian 12 package kage needs to build, test and render.
# Idempotent: it asks dpkg first and only calls apt-get for what is missing. Arguments name more
# packages to install the same way.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libopenimageio-dev openimageio-tools
  libopencolorio-dev
  libopenexr-dev libimath-dev
  libglm-dev
  nlohmann-json3-dev
  libcli11-dev
  libtbb-dev
  libgtest-dev libgmock-dev
  libbenchmark-dev
  clang libclang-rt-14-dev llvm
  # kage-view: Dear ImGui (its GLFW and OpenGL 3 backends ship as source in the package's
  # examples), GLFW and OpenGL; Xvfb, xauth and Mesa's software OpenGL for its tests.
  libimgui-dev libglfw3-dev libgl-dev
  xvfb xauth libgl1-mesa-dri
  # The multiplane example's drawn art (scripts/extract-example-art.sh, examples/ART.md): SuperTux's
  # game data, GPL-3+.
  supertux-data
  # The Python module (issue 13): pybind11, Python's headers, NumPy, pytest.
  python3-pybind11 python3-dev python3-numpy python3-pytest
  # Farm rendering: a real one-node Slurm cluster started by the tests (scripts/slurm-cluster.sh).
  slurm-wlm munge
)

# Extra packages a caller needs beside kage's own (bench/peers.sh passes the peer tools).
packages+=("$@")

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "kage setup: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
