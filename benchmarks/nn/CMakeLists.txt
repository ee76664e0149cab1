masa_benchmark(bench_nn SOURCES bench_demucs.cpp bench_lstm_mask.cpp DEPS masa::enhancement)
