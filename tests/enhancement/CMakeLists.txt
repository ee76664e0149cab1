masa_test(enhancement_tests
  SOURCES test_demucs.cpp test_demucs_stream.cpp test_convert.cpp test_lstm_mask.cpp
  DEPS masa::enhancement
  LABELS unit)

masa_test(demucs_agent_tests
  SOURCES test_demucs_agent.cpp test_lstm_mask_agent.cpp
  DEPS masa::agents masa::enhancement
  LABELS unit)

# Counting allocations replaces operator new and malloc: a binary of its own.
masa_test(demucs_alloc_tests
  SOURCES test_demucs_allocation.cpp
  DEPS masa::agents masa::enhancement masa_test_allocation_counter
  LABELS unit)

# masa convert-demucs end to end (exit codes, messages, the written file).
masa_test(convert_demucs_cli_tests
  SOURCES test_convert_cli.cpp
  DEPS masa::enhancement
  LABELS integration)
target_compile_definitions(convert_demucs_cli_tests PRIVATE MASA_BINARY="$<TARGET_FILE:masa>")
add_dependencies(convert_demucs_cli_tests masa)
