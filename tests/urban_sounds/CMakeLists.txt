masa_test(test_urban_sounds
  SOURCES test_urban_sounds.cpp
  DEPS masa::urban_sounds masa::dsp
  LABELS unit)
