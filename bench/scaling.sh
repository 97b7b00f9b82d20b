#!/usr/bin/env bash
# Long trials scale linearly (the performance issue's item 4): hdm analyze of synthetic walks the
# project makes, of 3, 30 and 100 strides at 120 Hz (397, 3,970 and 13,200 frames), 100 strides at
# 300 Hz (33,000 frames) and 3 strides at 1000 Hz (3,300 frames), with the wall time, frames per second
# and peak resident memory of each run, and the ratios against the 3-stride walk in the same run.
#   bench/scaling.sh [HDM_BINARY]   (default: build/hdm)
set -euo pipefail
hdm=${1:-build/hdm}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '%-22s %8s %9s %10s %9s %10s %8s\n' trial frames wall_s frames/s rss_mb time_x rss_x
base_s='' base_f='' base_rss=''
run() {
  local name=$1; shift
  "$hdm" synth --motion walk "$@" -o "$work/$name.trc" > /dev/null 2>&1
  local frames
  frames=$(awk 'NR == 3 { print $3; exit }' "$work/$name.trc")  # NumFrames in the TRC header
  /usr/bin/time -f '%e %M' -o "$work/$name.time" "$hdm" analyze "$work/$name.trc" --mass 75 -o "$work/$name.out" > /dev/null 2>&1
  read -r wall kb < "$work/$name.time"
  local rss
  rss=$(awk -v k="$kb" 'BEGIN { printf "%.1f", k / 1024 }')
  if [[ -z $base_s ]]; then base_s=$wall base_f=$frames base_rss=$rss; fi
  awk -v n="$name" -v f="$frames" -v w="$wall" -v r="$rss" -v bs="$base_s" -v bf="$base_f" -v br="$base_rss" \
    'BEGIN { printf "%-22s %8d %9.2f %10.0f %9.1f %9.2fx %7.2fx   (frames %.1fx)\n", n, f, w, f / w, r, w / bs, r / br, f / bf }'
}
run walk-3-strides --strides 3
run walk-30-strides --strides 30
run walk-100-strides --strides 100
run walk-100-strides-300hz --strides 100 --rate 300
run walk-3-strides-1000hz --strides 3 --rate 1000
