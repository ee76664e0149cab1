# Agents used only by tests (docs/design.md §3.1: test-only agents live under tests/).
add_library(masa_test_agents OBJECT test_agents.cpp test_eval_agents.cpp live_test_agents.cpp)
target_include_directories(masa_test_agents PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_options(masa_test_agents PRIVATE ${MASA_WARNINGS})
target_link_libraries(masa_test_agents PUBLIC masa::runtime)
