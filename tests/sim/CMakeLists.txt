masa_test(test_sim_unit
  SOURCES test_image_source.cpp test_rt60.cpp test_noise.cpp test_scene.cpp test_random_scene.cpp test_tdoa.cpp
  DEPS masa::sim masa::core masa::array_geometry masa::runtime masa::dsp
  TIMEOUT 600
  LABELS unit)

# Presets, spec parsing (libraries: scenes/) and the `masa sim` command (the binary, for runs).
masa_test(test_sim_cli
  SOURCES test_sim_cli.cpp
  DEPS masa::scenes masa::sim masa::runtime masa::audio_io masa::dsp nlohmann_json::nlohmann_json
  TIMEOUT 900
  LABELS integration)
target_compile_definitions(test_sim_cli PRIVATE MASA_BINARY="$<TARGET_FILE:masa>")
add_dependencies(test_sim_cli masa)
