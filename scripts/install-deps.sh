#!/usr/bin/env bash
# Installs every Debian 12 package hdm needs to build, test, fuzz and render its reports, and the npm
# packages of hdm view's front end (web/package-lock.json).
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
  libcpp-httplib-dev   # hdm view's HTTP server (src/cli/view_server.cpp)
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  libmujoco-dev        # MuJoCo 2.2.2: the independent check of the exported MJCF model (tests/model only)
  # the Python module (docs/python.md): pybind11 for Debian's python3, numpy; pytest, matplotlib (the
  # examples), pandas (to_dataframe) and mypy (stubtest) for its tests
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib python3-pandas mypy
  python3-pip python3-venv python3-setuptools python3-wheel  # `pip install .` from the checkout
  python3-zmq          # examples/stream: the sender and the effort trigger
  # hdm batch: its SQLite and PostgreSQL result stores, and the real services its tests start
  # (scripts/services/: a throwaway PostgreSQL 15 server, a one-node Slurm cluster with munge)
  libsqlite3-dev sqlite3 libpq-dev
  postgresql slurm-wlm munge
  # fuzzing and sanitizers (optional CMake targets)
  clang-14 libclang-rt-14-dev
  # report rendering check (headless browser for tests/report and scripts/render-report.sh)
  chromium
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
# Node.js and npm for hdm view's front end: the machine's own when it has them, else Debian's.
command -v npm >/dev/null 2>&1 || missing+=(nodejs npm)

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
else
  echo "install-deps: installing ${missing[*]}"
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# hdm view's front end (docs/view.md): the npm packages web/package-lock.json pins (three.js and uPlot,
# which the build copies beside the binary; playwright-core, which drives Debian's chromium in the
# browser tests), into web/node_modules; again only when the lock file changed.
web="$(cd "$(dirname "$0")/.." && pwd)/web"
if ! cmp -s "$web/package-lock.json" "$web/node_modules/.hdm-installed-lock" 2>/dev/null; then
  echo "install-deps: npm ci in $web"
  (cd "$web" && npm ci --no-audit --no-fund --loglevel=error)
  cp "$web/package-lock.json" "$web/node_modules/.hdm-installed-lock"
else
  echo "install-deps: web/node_modules matches web/package-lock.json"
fi
