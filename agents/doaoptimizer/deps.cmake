target_link_libraries(masa_agents PUBLIC masa::doa_optimization)
