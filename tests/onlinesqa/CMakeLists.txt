masa_test(test_onlinesqa_agent
  SOURCES test_onlinesqa_agent.cpp sqa_harness.cpp
  DEPS masa::agents masa::speech_corpus masa::quality_estimation
  LABELS unit TIMEOUT 120)
target_compile_definitions(test_onlinesqa_agent PRIVATE MASA_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/test-cache")
target_include_directories(test_onlinesqa_agent PRIVATE "${MASA_SOURCE_DIR}/agents")
# Counting allocations replaces operator new: a binary of its own.
masa_test(test_onlinesqa_allocation
  SOURCES test_onlinesqa_allocation.cpp sqa_harness.cpp
  DEPS masa::agents masa::speech_corpus masa_test_allocation_counter
  LABELS unit TIMEOUT 120)
target_compile_definitions(test_onlinesqa_allocation PRIVATE MASA_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/test-cache")
target_include_directories(test_onlinesqa_allocation PRIVATE "${MASA_SOURCE_DIR}/agents")
# The Brute pair (onlinesqa_brute + doaoptimizer_brute) in the offline executor.
masa_test(test_onlinesqa_brute
  SOURCES test_onlinesqa_brute.cpp sqa_harness.cpp
  DEPS masa::agents masa::runtime
  LABELS integration TIMEOUT 120)
target_include_directories(test_onlinesqa_brute PRIVATE "${MASA_SOURCE_DIR}/agents")
masa_test(test_onlinesqa_brute_allocation
  SOURCES test_onlinesqa_brute_allocation.cpp sqa_harness.cpp
  DEPS masa::agents masa::runtime masa_test_allocation_counter
  LABELS unit TIMEOUT 120)
target_include_directories(test_onlinesqa_brute_allocation PRIVATE "${MASA_SOURCE_DIR}/agents")
