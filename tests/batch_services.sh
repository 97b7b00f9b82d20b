#!/usr/bin/env bash
# CTest fixtures for hdm batch's service tests (tests/CMakeLists.txt): starts or stops a real
# PostgreSQL or single-node Slurm (scripts/services/) in a fresh /tmp folder, whose path is recorded
# in BUILD/services/NAME.dir for the tests. A service that cannot start fails the fixture, and every
# test that needs it then fails (CTest marks them failed, never skipped).
#   tests/batch_services.sh start|stop postgres|slurm BUILD_DIR
set -euo pipefail
action="$1" name="$2" build="$3"
here="$(cd "$(dirname "$0")/.." && pwd)"
record="$build/services/$name.dir"
mkdir -p "$build/services"
case "$action" in
  start)
    if [ -f "$record" ]; then "$here/scripts/services/$name.sh" stop "$(cat "$record")" >/dev/null 2>&1 || true; fi
    dir="$(mktemp -d /tmp/hdm-svc-XXXXXX)"
    echo "$dir" > "$record"
    if ! "$here/scripts/services/$name.sh" start "$dir"; then
      echo "batch_services: the $name service did not start (above); the tests that need it fail" >&2
      exit 1
    fi
    ;;
  stop)
    [ -f "$record" ] || exit 0
    dir="$(cat "$record")"
    "$here/scripts/services/$name.sh" stop "$dir" || true
    rm -f "$record"
    ;;
  *) echo "usage: $0 start|stop postgres|slurm BUILD_DIR" >&2; exit 2 ;;
esac
