masa_benchmark(bench_nn SOURCES bench_demucs.cpp DEPS masa::enhancement)
