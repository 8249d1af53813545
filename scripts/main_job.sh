#!/usr/bin/env bash
# The README's main-job command: set up, then run the default job and say where its output is.
# Today the default job renders the demo world's corridor camera; the closed-loop default scenario
# replaces it once the scenario runner lands.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/scripts/setup.sh"
out=${1:-$here/out/demo}
"${WAYFINDER_BUILD_DIR:-$here/build}/wayfinder" render --world "$here/worlds/demo/demo.xml" \
  --camera corridor --out "$out"
echo "main job done: open $out/rgb.png and $out/depth_preview.png"
