masa_test(test_localization
  SOURCES test_mic_pairs.cpp test_gcc_phat.cpp test_pair_lags_to_doa.cpp test_energy_gate.cpp
          test_circular_kalman.cpp test_doa_tracker.cpp test_sound_localizer.cpp far_field.cpp
  DEPS masa::localization masa::core masa::array_geometry
  LABELS unit TIMEOUT 60)
# The agent through the offline executor, bad input and its messages.
masa_test(test_soundloc_agent
  SOURCES test_soundloc_agent.cpp far_field.cpp
  DEPS masa_agents masa_test_agents masa::runtime masa::localization
  LABELS integration TIMEOUT 120)
# process() allocates nothing (tests/support allocation counter).
masa_test(test_soundloc_allocation
  SOURCES test_soundloc_allocation.cpp far_field.cpp
  DEPS masa_agents masa::runtime masa::localization masa_test_allocation_counter
  LABELS unit TIMEOUT 60)
# Scores soundloc on scene directories from `masa sim` (docs/results/soundloc.md).
add_executable(soundloc_eval soundloc_eval_main.cpp scene_eval.cpp)
target_compile_options(soundloc_eval PRIVATE ${MASA_WARNINGS})
target_link_libraries(soundloc_eval PRIVATE masa_agents masa::runtime masa::audio_io)
