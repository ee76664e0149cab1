masa_library(localization
  SOURCES
    src/mic_pairs.cpp
    src/spectra_to_gcc.cpp
    src/pair_lags_to_doa.cpp
    src/energy_gate.cpp
    src/circular_kalman.cpp
    src/doa_tracker.cpp
    src/sound_localizer.cpp
  DEPS masa::core masa::array_geometry masa::dsp
  PRIVATE_DEPS Eigen3::Eigen)
