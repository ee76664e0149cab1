# The masa command: one binary, one file per subcommand (cmd_*.cpp registers itself).

file(GLOB MASA_CLI_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(REMOVE_ITEM MASA_CLI_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/main.cpp")
# Commands as an object library so tests can drive them in-process and registrations survive.
add_library(masa_cli OBJECT ${MASA_CLI_SOURCES})
target_include_directories(masa_cli PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_options(masa_cli PRIVATE ${MASA_WARNINGS})
target_compile_definitions(masa_cli PRIVATE MASA_GIT_HASH="${MASA_GIT_HASH}" MASA_VERSION="${PROJECT_VERSION}")
# What the commands do lives in the libraries beside runtime/ (scenes, offline runs, evaluation,
# report, dashboard); the *.cmake files here add what the remaining commands link.
target_link_libraries(masa_cli PUBLIC masa::scenes masa::offline masa::evaluation masa::report masa::dashboard
                      masa::agents masa::runtime masa::audio_io masa::dsp CLI11::CLI11 spdlog::spdlog)
file(GLOB MASA_CLI_DEPS "${CMAKE_CURRENT_SOURCE_DIR}/*.cmake")
foreach(dep IN LISTS MASA_CLI_DEPS)
  include("${dep}")
endforeach()

add_executable(masa main.cpp)
target_compile_options(masa PRIVATE ${MASA_WARNINGS})
# Object libraries pass their objects only to direct consumers: name both.
target_link_libraries(masa PRIVATE masa_cli masa_agents)

# cmake --install: the program in bin/, what it reads at run time in share/masa/ (the FHS data
# directory, which rt::default_data_dir() finds from the program's own path). The dashboard's
# web assets are compiled into the program.
include(GNUInstallDirs)
install(TARGETS masa RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# (models/checkpoints/ holds training state to resume from: not needed to run.)
install(DIRECTORY "${PROJECT_SOURCE_DIR}/configs" "${PROJECT_SOURCE_DIR}/models" DESTINATION share/masa
        PATTERN "checkpoints" EXCLUDE)
