# The signals a simulated scene's sources play: speech from the speech corpus, urban sounds
# from the synthesizers. Shared by `masa sim` and the training tool.
masa_library(scene_signals SOURCES src/signal_provider.cpp
  DEPS masa::sim PRIVATE_DEPS masa::speech_corpus masa::urban_sounds masa::dsp)
