masa_benchmark(bench_quality_estimation SOURCES bench_qe_small.cpp DEPS masa::quality_estimation)
