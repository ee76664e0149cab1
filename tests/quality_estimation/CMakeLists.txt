masa_test(quality_estimation_tests
  SOURCES test_qe_small.cpp test_window_checks.cpp
  DEPS masa::quality_estimation
  LABELS unit)

# Counting allocations replaces operator new and malloc: a binary of its own.
masa_test(quality_estimation_alloc_tests
  SOURCES test_qe_allocation.cpp
  DEPS masa::quality_estimation masa_test_allocation_counter
  LABELS unit)
