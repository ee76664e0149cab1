# masa sim: the room simulator, its signals (speech corpus, urban synthesizers), scene YAML.
target_link_libraries(masa_cli PUBLIC masa::sim masa::scene_signals masa::speech_corpus masa::urban_sounds masa::dsp yaml-cpp PkgConfig::SNDFILE)
