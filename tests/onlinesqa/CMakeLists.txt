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
