# Non-intrusive speech quality estimation for onlinesqa: QE-S (docs/quality_estimation.md §1), a log-mel +
# conv + BiGRU + attention-pooling net that predicts STOI and SI-SDR of a 16 kHz window.
masa_library(quality_estimation
  SOURCES src/qe_small.cpp src/qe_mel_filterbank.cpp src/window_checks.cpp src/speech_windower.cpp
  DEPS masa::nn masa::voice_activity
  PRIVATE_DEPS masa::dsp)
