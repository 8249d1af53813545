#!/usr/bin/env bash
# The README's main-job command: set up, then run the default scenario end to end (a generated floor;
# the stack parses the plan image, routes from the EXIT to room 615 and guides the simulated walker by
# belt and voice) and say where its report is. Exit status is `wayfinder run`'s: 0 when the scenario's
# pass criteria hold, 1 when they do not, 2 on bad input.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/scripts/setup.sh"
out=${1:-$here/out/default}
export OMP_THREAD_LIMIT=1
exec "${WAYFINDER_BUILD_DIR:-$here/build}/wayfinder" run "$here/scenarios/default.yaml" --out "$out"
