masa_library(enhancement
  SOURCES src/sinc_resampler.cpp src/demucs_config.cpp src/demucs.cpp src/demucs_stream.cpp src/demucs_random.cpp src/demucs_convert.cpp
          src/lstm_mask.cpp
  DEPS masa::nn masa::dsp)
