#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) into build-fuzz/ and
# runs each for a bounded time on its committed seed corpus (fuzz/corpus/).
#   tools/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]   (default 60 s, all targets)
# New inputs found go to build-fuzz/corpus/<target>/, crashes to
# build-fuzz/crashes/<target>/; the script fails if any target crashed.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(weight_file gpd caffe onnx openvino)

cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DDOME_BUILD_FUZZ=ON -DDOME_BUILD_TESTS=OFF -DDOME_BUILD_BENCH=OFF >/dev/null
cmake --build build-fuzz -j"$(nproc)" --target "${targets[@]/#/fuzz_}"

status=0
for t in "${targets[@]}"; do
  corpus=build-fuzz/corpus/$t
  crashes=build-fuzz/crashes/$t
  mkdir -p "$corpus" "$crashes"
  echo "=== fuzz_$t for ${seconds}s"
  # -rss_limit_mb / -malloc_limit_mb make unbounded allocations a failure;
  # -timeout makes any single input taking over 10 s one.
  if ! build-fuzz/fuzz/fuzz_$t "$corpus" "fuzz/corpus/$t" -max_total_time="$seconds" \
      -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10 -max_len=65536 \
      -artifact_prefix="$crashes/" -print_final_stats=1 2>&1 | tail -n 25; then
    status=1
  fi
  if [ -n "$(ls -A "$crashes")" ]; then
    echo "fuzz_$t: crash inputs in $crashes"
    status=1
  fi
done
exit $status
