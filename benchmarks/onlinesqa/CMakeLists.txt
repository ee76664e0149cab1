masa_benchmark(bench_onlinesqa
  SOURCES bench_onlinesqa.cpp
  DEPS masa::agents masa::quality_estimation masa::voice_activity)
target_include_directories(bench_onlinesqa PRIVATE "${MASA_SOURCE_DIR}/agents")
