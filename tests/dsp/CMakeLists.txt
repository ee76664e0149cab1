masa_test(test_fir_decimator
  SOURCES test_fir_decimator.cpp
  DEPS masa::dsp
  LABELS unit)
