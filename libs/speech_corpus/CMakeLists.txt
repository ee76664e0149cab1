# Speech corpus from the asterisk-core-sounds-*-g722 packages (decoded with the ffmpeg command).
masa_library(speech_corpus SOURCES src/speech_corpus.cpp src/prompt_processing.cpp DEPS masa::dsp)
