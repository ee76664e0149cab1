add_library(masa_beamforming_scenes STATIC far_field_scene.cpp)
target_include_directories(masa_beamforming_scenes PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_options(masa_beamforming_scenes PRIVATE ${MASA_WARNINGS})
target_link_libraries(masa_beamforming_scenes PUBLIC masa::array_geometry masa::runtime masa::dsp PRIVATE masa::speech_corpus)

masa_test(beamforming_tests
  SOURCES beamforming_test.cpp
  DEPS masa::beamforming masa_beamforming_scenes
  LABELS unit)

masa_test(beamform_agent_tests
  SOURCES beamform_agent_test.cpp
  DEPS masa_agents masa_test_agents masa_beamforming_scenes masa::beamforming
  LABELS unit)

# Allocation counting replaces the global operator new, so it gets a binary of its own.
masa_test(beamform_alloc_tests
  SOURCES beamform_alloc_test.cpp
  DEPS masa_agents masa_beamforming_scenes masa_test_allocation_counter
  LABELS unit)

masa_test(beamform_acceptance_tests
  SOURCES beamform_acceptance_test.cpp
  DEPS masa_agents masa_beamforming_scenes masa::beamforming masa::dsp masa::metrics
  LABELS slow
  TIMEOUT 120)
