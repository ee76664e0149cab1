target_link_libraries(masa_agents PUBLIC masa::live)
