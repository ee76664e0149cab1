# The synthetic closed loop (quality landscape + onlinesqa/soundloc stand-ins) shared by the
# tests and the protocol program.
add_library(masa_doaopt_closed_loop STATIC closed_loop.cpp doaopt_protocol.cpp)
target_include_directories(masa_doaopt_closed_loop PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_options(masa_doaopt_closed_loop PRIVATE ${MASA_WARNINGS})
target_link_libraries(masa_doaopt_closed_loop PUBLIC masa::doa_optimization masa::core)

# docs/results/doaoptimizer.md: ninja doaopt_protocol && build-x/tests/doa_optimization/doaopt_protocol
add_executable(doaopt_protocol doaopt_protocol_main.cpp)
target_compile_options(doaopt_protocol PRIVATE ${MASA_WARNINGS})
target_link_libraries(doaopt_protocol PRIVATE masa_doaopt_closed_loop)

# The library on synthetic quality landscapes.
masa_test(test_doa_optimization
  SOURCES test_merge_statistics.cpp test_estimate_intake.cpp test_doa_optimizer.cpp test_closed_loop.cpp test_brute_search.cpp
  DEPS masa_doaopt_closed_loop masa::doa_optimization masa::core
  LABELS unit TIMEOUT 60)
# Both agents through the offline executor, fed by the test agents of doaopt_test_agents.cpp.
masa_test(test_doaoptimizer_agents
  SOURCES test_doaoptimizer_agents.cpp doaopt_test_agents.cpp
  DEPS masa_agents masa::runtime masa::doa_optimization
  LABELS integration TIMEOUT 120)
# Callbacks, timers and the library allocate nothing once running (tests/support allocation counter).
masa_test(test_doaoptimizer_allocation
  SOURCES test_doaoptimizer_allocation.cpp doaopt_test_agents.cpp
  DEPS masa_agents masa::runtime masa::doa_optimization masa_test_allocation_counter
  LABELS unit TIMEOUT 60)
# The synthetic protocol at the default parameters (a regression guard on docs/results/doaoptimizer.md).
masa_test(test_doaopt_protocol
  SOURCES test_doaopt_protocol.cpp
  DEPS masa_doaopt_closed_loop
  LABELS integration TIMEOUT 120)
