masa_test(test_metrics
  SOURCES test_stoi.cpp test_sdr.cpp test_doa_error.cpp test_alignment.cpp test_pesq.cpp
  DEPS masa::metrics masa::audio_io nlohmann_json::nlohmann_json
  LABELS unit)
# The commands in-process (so the test-only agents of tests/test_agents are available).
masa_test(test_metrics_commands
  SOURCES test_masa_metrics_cli.cpp test_masa_eval.cpp
  DEPS masa_cli masa_agents masa_test_agents masa::metrics masa::audio_io masa::dsp nlohmann_json::nlohmann_json
  LABELS integration)
