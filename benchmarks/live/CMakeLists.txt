# Bridge latency/loss characterization (a measurement program, not a Google Benchmark: it runs in
# real time against a private JACK dummy server and two `masa agent` processes over DDS).
if(NOT TARGET masa_test_host)
  return()  # built with the tests (tests/dds)
endif()
add_executable(bridge_characterize bridge_characterize.cpp)
target_compile_options(bridge_characterize PRIVATE ${MASA_WARNINGS})
target_include_directories(bridge_characterize PRIVATE "${PROJECT_SOURCE_DIR}/tests/live")
target_link_libraries(bridge_characterize PRIVATE masa::live nlohmann_json::nlohmann_json)
target_compile_definitions(bridge_characterize PRIVATE MASA_SOURCE_DIR="${MASA_SOURCE_DIR}" MASA_BIN="$<TARGET_FILE:masa_test_host>")
add_dependencies(bridge_characterize masa_test_host)
