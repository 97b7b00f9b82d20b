#!/usr/bin/env bash
# Configures and builds hdm into ./build (Release with debug info). Extra arguments go to CMake.
set -euo pipefail
cd "$(dirname "$0")/.."
generator=()
command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@"
elif [ $# -gt 0 ]; then
  cmake -S . -B build "$@"
fi
cmake --build build -j "$(nproc)"
# The Python module (docs/python.md) where Debian's python3 finds it: /usr/local/lib/python3.X/dist-packages.
if [ -d build/python/hdm ]; then
  if [ "$(id -u)" -eq 0 ]; then
    cmake --install build --component python --prefix /usr/local >/dev/null
    # Checked from outside the tree, as a user would import it.
    version=$(cd / && env -u PYTHONPATH /usr/bin/python3 -c "import hdm; print(hdm.__version__)")
    echo "build: the Python module $version is installed for /usr/bin/python3 (import hdm)"
  else
    echo "build: the Python module is in build/python (PYTHONPATH=$PWD/build/python); as root, build.sh installs it for /usr/bin/python3"
  fi
fi
