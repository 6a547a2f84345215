#!/usr/bin/env bash
# Installs every Debian 12 package photonmap needs to build, test and benchmark.
# Used by README's first command and by .ci/run. docker/Dockerfile installs
# only what compiling needs (docker/build-packages.txt).
# Recommends stay on: the toolchain probe (shared/TOOLCHAIN.md) installed with them.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y \
  build-essential cmake ninja-build ccache pkg-config git ca-certificates \
  libembree-dev libopenexr-dev libtinygltf-dev libglm-dev libflann-dev \
  libcpp-httplib-dev nlohmann-json3-dev libstb-dev libtbb-dev liblz4-dev \
  libgtest-dev libgmock-dev clang libclang-rt-14-dev libomp-14-dev \
  python3 python3-venv python3-numpy python3-matplotlib python3-requests python3-pytest \
  chromium chromium-driver python3-selenium fonts-liberation \
  curl haproxy golang-go
