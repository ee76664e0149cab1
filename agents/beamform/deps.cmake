target_link_libraries(masa_agents PUBLIC masa::beamforming masa::dsp)
