# Speech corpus from the asterisk-core-sounds-*-g722 (ffmpeg), klettres-data and ktuberling-data (libsndfile) packages.
masa_library(speech_corpus SOURCES src/speech_corpus.cpp src/prompt_processing.cpp DEPS masa::dsp masa::audio_io PRIVATE_DEPS masa::subprocess)
