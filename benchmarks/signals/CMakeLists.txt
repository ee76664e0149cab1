masa_benchmark(bench_signals SOURCES bench_signals.cpp DEPS masa::speech_corpus masa::urban_sounds)
