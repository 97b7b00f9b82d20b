#!/usr/bin/env bash
# Installs every Debian 12 package hdm needs to build, test, fuzz and render its reports.
# Idempotent: running it again installs nothing new. Needs root (or sudo).
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake pkg-config ninja-build git
  # libraries
  libode-dev           # Open Dynamics Engine 0.16.2, double precision
  libeigen3-dev        # linear algebra, rotations
  libtomlplusplus-dev  # model and parameter files (TOML)
  nlohmann-json3-dev   # JSON summaries
  libcli11-dev         # command line
  libzmq3-dev cppzmq-dev  # hdm stream: ZeroMQ sockets (docs/stream.md)
  libfmt-dev           # formatting
  libexpat1-dev        # XML: reading OpenSim .osim models (io/xml_tree.h)
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  libmujoco-dev        # MuJoCo 2.2.2: the independent check of the exported MJCF model (tests/model only)
  # the Python module (docs/python.md): pybind11 for Debian's python3, numpy; pytest, matplotlib (the
  # examples), pandas (to_dataframe) and mypy (stubtest) for its tests
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib python3-pandas mypy
  python3-pip python3-venv python3-setuptools python3-wheel  # `pip install .` from the checkout
  python3-zmq          # examples/stream: the sender and the effort trigger
  # fuzzing and sanitizers (optional CMake targets)
  clang-14 libclang-rt-14-dev
  # report rendering check (headless browser for tests/report and scripts/render-report.sh)
  chromium
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
