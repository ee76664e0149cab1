masa_library(dsp SOURCES src/resampler.cpp src/real_fft.cpp src/fir_decimator.cpp DEPS masa::core PRIVATE_DEPS PkgConfig::SOXR PkgConfig::FFTW3F PkgConfig::FFTW3)
