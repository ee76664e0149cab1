masa_library(dsp SOURCES src/resampler.cpp DEPS masa::core PRIVATE_DEPS PkgConfig::SOXR)
