masa_test(test_urban_sounds
  SOURCES test_urban_sounds.cpp
  DEPS masa::urban_sounds PkgConfig::FFTW3F
  LABELS unit)
