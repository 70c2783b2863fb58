#!/usr/bin/env bash
# Builds Dome (installing its Debian packages if missing) and runs its main
# job on the built-in default: `dome demo` makes a synthetic tabletop scene,
# detects grasps on it and writes out/demo/grasps.json and grasps.png.
# Extra arguments go to `dome demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
mkdir -p out
exec build/dome demo --out out/demo "$@"
