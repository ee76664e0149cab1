target_link_libraries(masa_agents PUBLIC masa::voice_activity masa::quality_estimation masa::nn)
target_link_libraries(masa_agents PUBLIC masa::beamforming masa::dsp)
