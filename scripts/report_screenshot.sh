#!/usr/bin/env bash
# The README's screenshot, made again from the main job's report: runs the default scenario into
# out/default (or $1) with the built binary, then has headless Chromium draw the top of its
# report.html into docs/report_screenshot.png. Needs a build (scripts/setup.sh) and Debian's chromium.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${1:-$here/out/default}
export OMP_THREAD_LIMIT=1
status=0
"${WAYFINDER_BUILD_DIR:-$here/build}/wayfinder" run "$here/scenarios/default.yaml" --out "$out" --quiet || status=$?
if [[ $status -gt 1 ]]; then
  echo "report_screenshot.sh: the run failed with exit status $status (see $out/events.log)" >&2
  exit "$status"
fi
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --user-data-dir="$profile" \
  --window-size=1100,1500 --screenshot="$here/docs/report_screenshot.png" "file://$out/report.html" 2>/dev/null
echo "docs/report_screenshot.png from $out/report.html"
