# truth.json (docs/scene_format.md) read in one place for every reader of a scene: evaluation,
# reports, the dashboard, training's evaluation.
masa_library(scene_truth SOURCES src/scene_truth.cpp DEPS masa::metrics masa::array_geometry nlohmann_json::nlohmann_json)
