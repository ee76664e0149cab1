find_package(Threads REQUIRED)
masa_library(runtime
  SOURCES
    src/agent.cpp
    src/agent_catalog.cpp
    src/array_config.cpp
    src/audio_edge.cpp
    src/bus.cpp
    src/deferred_work.cpp
    src/graph.cpp
    src/messages.cpp
    src/offline_executor.cpp
    src/offline_input.cpp
    src/parameters.cpp
    src/registry.cpp
    src/run_recorder.cpp
    src/set_config.cpp
    src/topic_type.cpp
  DEPS masa::core masa::array_geometry masa::dsp masa::audio_io nlohmann_json::nlohmann_json
  PRIVATE_DEPS yaml-cpp Threads::Threads)
target_compile_definitions(masa_runtime PRIVATE MASA_SOURCE_DIR="${MASA_SOURCE_DIR}")
add_subdirectory(live)
add_subdirectory(dds)
