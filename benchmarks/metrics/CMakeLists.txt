masa_benchmark(bench_metrics SOURCES bench_metrics.cpp DEPS masa::metrics)
