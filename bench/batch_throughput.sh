#!/usr/bin/env bash
# hdm batch's throughput on this machine (docs/batch.md, "Performance"): the same trials with --jobs 1
# and --jobs 2 (and more when given), each into a fresh output folder in the same run, printing trials
# per second, the ratio against one worker, the peak memory and the catalog's share of the trial time.
#   bench/batch_throughput.sh [HDM] [TRIALS] [JOBS...]     (default: build/hdm, 8 trials, jobs 1 2)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
hdm="${1:-$here/build/hdm}"
n="${2:-8}"
shift $(( $# > 2 ? 2 : $# )) || true
jobs=("$@")
[ ${#jobs[@]} -gt 0 ] || jobs=(1 2)
work="$(mktemp -d /tmp/hdm-batch-bench-XXXXXX)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/trials"
cmu="$here/data/trials/cmu-02_01-walk.c3d"
echo "path,subject" > "$work/manifest.csv"
for ((k = 0; k < n; k++)); do
  if (( k == 0 )) && [ -f "$cmu" ]; then
    cp "$cmu" "$work/trials/cmu_02_01.c3d"
    echo "trials/cmu_02_01.c3d,cmu02" >> "$work/manifest.csv"
  else
    "$hdm" synth --motion walk --strides 3 --noise-mm 2 --seed "$k" -o "$work/trials/walk$k.c3d" >/dev/null
    echo "trials/walk$k.c3d,synth" >> "$work/manifest.csv"
  fi
done
base=""
printf "%-6s %10s %12s %12s %14s %16s\n" jobs wall_s trials/s ratio peak_rss_MB catalog_%_of_trial
for j in "${jobs[@]}"; do
  json="$("$hdm" batch "$work/manifest.csv" -o "$work/out$j" --jobs "$j" --json --no-progress)"
  python3 - "$j" "$base" <<PY
import json, sys
r = json.loads('''$json''')
j, base = sys.argv[1], sys.argv[2]
rate = r["trials_per_s"]
ratio = rate / float(base) if base else 1.0
print("%-6s %10.2f %12.3f %12.2f %14.0f %16.3f" % (j, r["wall_s"], rate, ratio, r["peak_rss_mb"], r["catalog_percent_of_trial_time"]))
PY
  [ -n "$base" ] || base="$(python3 -c "import json; print(json.loads('''$json''')['trials_per_s'])")"
done
