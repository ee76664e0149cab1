masa_benchmark(beamform_bench
  SOURCES beamform_bench.cpp
  DEPS masa::beamforming masa_agents masa_beamforming_scenes)
