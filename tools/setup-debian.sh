#!/usr/bin/env bash
# Installs everything libcatageo needs to build and test, from Debian 12's
# packages only. Run as root on a fresh machine.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends \
  build-essential cmake ninja-build pkg-config python3 \
  libopencv-dev libcgal-dev libeigen3-dev libyaml-cpp-dev libpugixml-dev \
  libgtest-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev \
  pybind11-dev python3-dev python3-numpy python3-pytest
