# Every agents/<name>/*.cpp joins one object library: objects keep their MASA_REGISTER_AGENT
# registrations, which a static archive would let the linker drop.
file(GLOB MASA_AGENT_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp")
add_library(masa_agents OBJECT ${MASA_AGENT_SOURCES})
add_library(masa::agents ALIAS masa_agents)
target_compile_options(masa_agents PRIVATE ${MASA_WARNINGS})
target_link_libraries(masa_agents PUBLIC masa::runtime)
# Libraries an agent adapts: each agent folder may add a deps.cmake that calls
# target_link_libraries(masa_agents PUBLIC masa::<lib>).
file(GLOB MASA_AGENT_DEPS "${CMAKE_CURRENT_SOURCE_DIR}/*/deps.cmake")
foreach(dep IN LISTS MASA_AGENT_DEPS)
  include("${dep}")
endforeach()
