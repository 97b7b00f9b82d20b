#!/usr/bin/env bash
# The README's main command: installs the Debian packages, builds, and runs the main job.
# Until the analysis pipeline lands, the main job is the standing demo.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
./build/hdm demo stand "$@"
