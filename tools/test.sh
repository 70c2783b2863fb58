#!/usr/bin/env bash
# Builds Dome and runs the whole test suite once per kernel path the CPU
# supports (DOME_ISA=scalar, avx2, avx512), as CI does.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
isas="scalar"
grep -qw avx2 /proc/cpuinfo && grep -qw fma /proc/cpuinfo && isas="$isas avx2"
grep -qw avx512f /proc/cpuinfo && isas="$isas avx512"
for isa in $isas; do
  echo "=== tests with DOME_ISA=$isa"
  (cd build && DOME_ISA=$isa ctest --output-on-failure -j"$(nproc)")
done
