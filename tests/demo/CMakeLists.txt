# `masa demo` in-process (tests/metrics/cli_capture.hpp). Random-weight model files are written
# by the tests themselves, so neither binary needs the trained models in models/.
set(MASA_DEMO_TEST_DEPS masa_cli masa_agents masa::enhancement masa::quality_estimation masa::nn masa::audio_io
    nlohmann_json::nlohmann_json)
# Bad inputs (refused before anything is simulated or written).
masa_test(test_masa_demo_errors
  SOURCES test_masa_demo_errors.cpp demo_test_support.cpp
  DEPS ${MASA_DEMO_TEST_DEPS}
  LABELS integration)
target_include_directories(test_masa_demo_errors PRIVATE "${MASA_SOURCE_DIR}/tests/metrics")
# The table beside the paper's and the ordering it must show (evaluation/ alone).
masa_test(test_paper_comparison
  SOURCES test_paper_comparison.cpp
  DEPS masa::evaluation
  LABELS unit)
# The whole demo on a 10-s version of the paper scene: four sets, table, WAVs, reports, cache
# (about 5 s on the 2-core VM: integration, not slow).
masa_test(test_masa_demo
  SOURCES test_masa_demo.cpp demo_test_support.cpp
  DEPS ${MASA_DEMO_TEST_DEPS}
  LABELS integration
  TIMEOUT 600)
target_include_directories(test_masa_demo PRIVATE "${MASA_SOURCE_DIR}/tests/metrics")
# `masa doa-protocol`: scoring, grid, refusals, and a short protocol on a 24-s paper scene
# (random-weight models; about 20 s on the 2-core VM).
masa_test(test_doa_protocol
  SOURCES test_doa_protocol.cpp demo_test_support.cpp
  DEPS ${MASA_DEMO_TEST_DEPS}
  LABELS integration
  TIMEOUT 600)
target_include_directories(test_doa_protocol PRIVATE "${MASA_SOURCE_DIR}/tests/metrics")
