#!/usr/bin/env bash
# The README's test command: set up (packages, configure, build), then run every test with ctest.
# Tests labelled `egl` render through Mesa's llvmpipe when there is no GPU; tests reading
# ../shared/data skip with a message when it is absent.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/scripts/setup.sh"
build_dir=${WAYFINDER_BUILD_DIR:-$here/build}
ctest --test-dir "$build_dir" --output-on-failure -j "${WAYFINDER_JOBS:-$(nproc)}" "$@"
