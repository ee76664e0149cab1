# Scene directories (docs/scene_format.md): scene specs read from YAML, rendered by the room
# simulator and written whole or not at all (temp_dirs: beside the destination, renamed into
# place). `masa sim`, `masa demo`, `masa eval` and the offline runs use it.
find_package(Threads REQUIRED)  # temp_dirs' signal watcher
masa_library(scenes
  SOURCES src/sim_scene.cpp src/temp_dirs.cpp
  DEPS masa::sim masa::scene_signals masa::runtime nlohmann_json::nlohmann_json
  PRIVATE_DEPS masa::audio_io masa::speech_corpus masa::urban_sounds masa::dsp yaml-cpp PkgConfig::SNDFILE Threads::Threads)
