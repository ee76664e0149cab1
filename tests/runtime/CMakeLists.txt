masa_test(test_runtime_unit
  SOURCES test_parameters.cpp test_messages.cpp test_set_config.cpp test_array_config.cpp test_graph.cpp
  DEPS masa::runtime masa_test_agents masa_agents
  LABELS unit)
masa_test(test_offline_executor
  SOURCES test_offline_executor.cpp
  DEPS masa::runtime masa_test_agents masa_agents
  LABELS unit)
masa_test(test_realtime_allocation
  SOURCES test_realtime_allocation.cpp
  DEPS masa::runtime masa_test_agents masa_agents masa_test_allocation_counter
  LABELS unit)
masa_test(test_deferred_work
  SOURCES test_deferred_work.cpp
  DEPS masa::runtime
  LABELS unit)
masa_test(test_offline_input
  SOURCES test_offline_input.cpp
  DEPS masa::runtime masa_test_allocation_counter
  LABELS unit)
masa_test(test_masa_cli
  SOURCES test_masa_cli.cpp
  DEPS masa::runtime masa::audio_io nlohmann_json::nlohmann_json
  LABELS integration)
target_compile_definitions(test_masa_cli PRIVATE MASA_BINARY="$<TARGET_FILE:masa>")
add_dependencies(test_masa_cli masa)
masa_test(test_shipped_sets
  SOURCES test_shipped_sets.cpp
  DEPS masa::runtime masa_agents
  LABELS unit)
