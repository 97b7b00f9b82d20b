#!/usr/bin/env bash
# Renders an hdm HTML report with headless Chromium (Debian package chromium, see install-deps.sh).
#   scripts/render-report.sh REPORT.html OUT.png [HEIGHT_PX]   screenshot, 1200 px wide (height default 3000)
#   scripts/render-report.sh --dump-dom REPORT.html            the DOM Chromium parsed, on stdout
# The page is loaded from disk; the report needs no network. Exit status 0 only on success.
set -euo pipefail

usage() {
  sed -n '2,5p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

browser="${CHROMIUM:-/usr/bin/chromium}"
[ -x "$browser" ] || { echo "render-report: $browser not found; run scripts/install-deps.sh (package chromium)" >&2; exit 1; }

mode=screenshot
if [ "${1:-}" = "--dump-dom" ]; then
  mode=dom
  shift
  [ $# -eq 1 ] || usage
else
  [ $# -eq 2 ] || [ $# -eq 3 ] || usage
fi
report="$1"
[ -f "$report" ] || { echo "render-report: $report: no such file" >&2; exit 1; }
report="$(realpath "$report")"
report="${report// /%20}"  # file URL

profile="$(mktemp -d)"
log="$profile/chromium.log"
trap 'rm -rf "$profile"' EXIT

flags=(--headless --disable-gpu --hide-scrollbars --disable-dev-shm-usage --no-first-run --no-default-browser-check
       --disable-extensions --mute-audio "--user-data-dir=$profile/profile")
# Chromium refuses to run as root with its sandbox.
if [ "$(id -u)" -eq 0 ]; then flags+=(--no-sandbox); fi

if [ "$mode" = dom ]; then
  if ! timeout 120 "$browser" "${flags[@]}" --dump-dom "file://$report" 2>"$log"; then
    echo "render-report: chromium failed on $report:" >&2
    cat "$log" >&2
    exit 1
  fi
  exit 0
fi

out="$2"
height="${3:-3000}"
out_dir="$(cd "$(dirname "$out")" && pwd)" || { echo "render-report: the folder of $out does not exist" >&2; exit 1; }
out="$out_dir/$(basename "$out")"
rm -f "$out"
if ! timeout 120 "$browser" "${flags[@]}" "--window-size=1200,$height" "--screenshot=$out" "file://$report" >"$log" 2>&1 || [ ! -s "$out" ]; then
  echo "render-report: chromium did not write $out:" >&2
  cat "$log" >&2
  exit 1
fi
echo "render-report: wrote $out (1200x$height)"
