masa_library(beamforming
  SOURCES src/steering.cpp src/wola.cpp src/phase_mask.cpp src/mvdr.cpp src/beamformer.cpp
  DEPS masa::core masa::array_geometry masa::dsp)
