#!/usr/bin/env bash
# The README's test command: installs the Debian packages, builds, and runs the whole test suite.
# Tests that need ../shared/data skip with a message naming the folder when it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
ctest --test-dir build --output-on-failure -j "$(nproc)" "$@"
