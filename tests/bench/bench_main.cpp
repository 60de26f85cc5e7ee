// Google Benchmark entry point for station_bench.
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
