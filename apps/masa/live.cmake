# The live commands (agent, live, coord, play, record) need the JACK and DDS runtimes.
target_link_libraries(masa_cli PUBLIC masa::live masa::dds yaml-cpp)
