#!/usr/bin/env bash
# The README's main command: installs the Debian packages, builds, makes a synthetic running trial
# whose ground forces are known (the built-in run plan; no external data needed) and runs the whole
# analysis on it with the default support, comparing the estimated forces with the known ones.
# Output: out/run.c3d, out/run_true_grf.mot and out/analysis/ (subject.toml, ik/, id/, power.sto,
# summary.json, report.html).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
mkdir -p out
./build/hdm synth --motion run -o out/run.c3d
# The trial's force plates carry the known forces; hdm analyze compares them with its estimate
# (contact_vs_plates in summary.json) and does not use them.
./build/hdm analyze out/run.c3d --mass 87.5812 -o out/analysis "$@"  # prints the path of report.html
