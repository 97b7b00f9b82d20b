#!/usr/bin/env bash
# The README's main command: installs the Debian packages, builds, and analyses a real walk shipped
# with the project (data/trials/cmu-02_01-walk.c3d: CMU trial 02_01, 41 markers at 120 Hz, no force
# plates) with the default support: calibration, pose fitting, inverse dynamics with the ground forces
# estimated from the motion, the replays, joint power and work, and the gait analysis. It ends with the
# walk's spatiotemporal line (speed, cadence, stride and step length, stance, double support) and the
# path of the report.
# Output: out/cmu-02_01-walk/ (subject.toml, ik/, id/, power.sto, gait_cycle.csv, summary.json,
# report.html, manifest.json).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
mkdir -p out
./build/hdm analyze data/trials/cmu-02_01-walk.c3d -o out/cmu-02_01-walk "$@"
