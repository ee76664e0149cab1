target_link_libraries(masa_agents PUBLIC masa::stream_buffers)
