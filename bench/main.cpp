// Google Benchmark microbenchmarks of Dome: one file per area in bench/.
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
