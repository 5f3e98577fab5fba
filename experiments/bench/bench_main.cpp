// qnav_bench: every stage benchmark in one binary (--benchmark_filter picks stages).
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
