masa_library(doa_optimization
  SOURCES
    src/merge_statistics.cpp
    src/estimate_intake.cpp
    src/doa_optimizer.cpp
    src/doa_corrector.cpp
    src/brute_search.cpp
  DEPS masa::core)
