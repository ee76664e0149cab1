masa_test(test_metrics
  SOURCES test_stoi.cpp test_sdr.cpp test_doa_error.cpp
  DEPS masa::metrics masa::audio_io nlohmann_json::nlohmann_json
  LABELS unit)
