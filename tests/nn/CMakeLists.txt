masa_test(nn_tests
  SOURCES test_safetensors.cpp test_layers.cpp
  DEPS masa::nn
  LABELS unit)

# Counting allocations replaces the global operator new and malloc, so it gets its own binary.
masa_test(nn_alloc_tests
  SOURCES test_nn_allocation.cpp
  DEPS masa::nn masa_test_allocation_counter
  LABELS unit)
