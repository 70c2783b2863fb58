#!/usr/bin/env bash
# Builds Dome (installing its Debian packages if missing) and runs its main
# job on the built-in default: a benchmark of all five networks on all cores.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
exec build/dome bench --threads "$(nproc)" "$@"
