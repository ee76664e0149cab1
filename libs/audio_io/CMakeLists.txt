masa_library(audio_io SOURCES src/wav_file.cpp PRIVATE_DEPS PkgConfig::SNDFILE)
