# `masa report`: a run directory as one HTML page (inline SVG charts) and PNG figures (through
# rsvg-convert, libs/subprocess), with θ_corr's DOA error when the scene's truth is known.
masa_library(report
  SOURCES src/run_report.cpp src/svg_chart.cpp
  DEPS masa::runtime nlohmann_json::nlohmann_json  # runtime: its ConfigError is what the readers throw
  PRIVATE_DEPS masa::metrics masa::scene_truth masa::subprocess spdlog::spdlog)
