masa_test(test_classification
  SOURCES test_classification.cpp
  DEPS masa::classification nlohmann_json::nlohmann_json
  LABELS unit TIMEOUT 60)
# The seeded training set: deterministic, labelled, at the requested levels (~25 s; a cold
# machine first decodes the five voices into the corpus cache).
masa_test(test_urban_training_set
  SOURCES test_urban_training_set.cpp
  DEPS masa::urban_training
  LABELS integration TIMEOUT 300)
# The agent through the offline executor with the shipped model: what it publishes and the
# errors it gives.
masa_test(test_freqselect_agent
  SOURCES test_freqselect_agent.cpp
  DEPS masa_agents masa::runtime masa::urban_sounds masa::speech_corpus
  LABELS integration TIMEOUT 120)
# process() and the timers allocate nothing (tests/support allocation counter).
masa_test(test_freqselect_allocation
  SOURCES test_freqselect_allocation.cpp
  DEPS masa_agents masa::runtime masa::urban_sounds masa_test_allocation_counter
  LABELS unit TIMEOUT 60)
# soundloc with and without freqselect's masks on a talker + car horn scene (docs/results/freqselect.md).
add_executable(freqselect_scene_eval freqselect_scene_eval.cpp ${CMAKE_SOURCE_DIR}/tests/localization/far_field.cpp)
target_compile_options(freqselect_scene_eval PRIVATE ${MASA_WARNINGS})
target_include_directories(freqselect_scene_eval PRIVATE ${CMAKE_SOURCE_DIR}/tests/localization)
target_compile_definitions(freqselect_scene_eval PRIVATE MASA_SOURCE_DIR="${MASA_SOURCE_DIR}")
target_link_libraries(freqselect_scene_eval PRIVATE masa_agents masa::runtime masa::urban_sounds masa::speech_corpus masa::array_geometry)
