#!/usr/bin/env bash
# The README's main command: installs the Debian packages, builds, makes a synthetic walking trial
# with the built-in walk plan (no external data needed) and runs the whole analysis on it.
# Output: out/walk.c3d and out/analysis/ (subject.toml, ik/, id/, power.sto, summary.json, report.html).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
mkdir -p out
./build/hdm synth --motion walk -o out/walk.c3d
# The walk is a kinematic plan that no body balanced on its own feet can follow (docs/dynamics.md), so
# the pelvis residual carries the ground's share; real trials run in contact mode by default.
./build/hdm analyze out/walk.c3d --mass 75 --support residual -o out/analysis "$@"  # prints the path of report.html
