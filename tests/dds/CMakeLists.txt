# DDS transport tests. Loopback only: every test sets CYCLONEDDS_URI to 127.0.0.1 without
# multicast and a private ROS_DOMAIN_ID (live_test_support.hpp).
enable_language(C)
find_package(CycloneDDS REQUIRED)
set(_idl_dir "${PROJECT_SOURCE_DIR}/interfaces/idl")
set(_idl Time Header Float32 DOA Frequencies)
list(TRANSFORM _idl PREPEND "${_idl_dir}/")
list(TRANSFORM _idl APPEND ".idl")
# The ROS 2 stand-in: types without XTypes information (idlc -t), as a ROS 2 middleware has them.
idlc_generate(TARGET masa_probe_idl FILES ${_idl} INCLUDES "${_idl_dir}" DEFAULT_EXTENSIBILITY final NO_TYPE_INFO)
add_executable(ros2_probe ros2_probe.c)
target_link_libraries(ros2_probe PRIVATE masa_probe_idl CycloneDDS::ddsc m)

set(_cli "${PROJECT_SOURCE_DIR}/apps/masa")
# The masa command with the test agents linked in (every command, from the masa_cli objects).
add_executable(masa_test_host ${_cli}/main.cpp)
target_compile_options(masa_test_host PRIVATE ${MASA_WARNINGS})
target_link_libraries(masa_test_host PRIVATE masa_cli masa_agents masa_test_agents)

masa_test(dds_unit_test SOURCES dds_unit_test.cpp DEPS masa::dds LABELS unit)
masa_test(dds_loopback_test SOURCES dds_loopback_test.cpp DEPS masa::dds LABELS integration TIMEOUT 60)
target_include_directories(dds_loopback_test PRIVATE "${PROJECT_SOURCE_DIR}/tests/live")
masa_test(dds_ros2_probe_test SOURCES dds_ros2_probe_test.cpp DEPS nlohmann_json::nlohmann_json PkgConfig::JACK LABELS integration TIMEOUT 120)
target_include_directories(dds_ros2_probe_test PRIVATE "${PROJECT_SOURCE_DIR}/tests/live")
target_compile_definitions(dds_ros2_probe_test PRIVATE MASA_TEST_HOST="$<TARGET_FILE:masa_test_host>" ROS2_PROBE="$<TARGET_FILE:ros2_probe>")
add_dependencies(dds_ros2_probe_test masa_test_host ros2_probe)
masa_test(dds_security_test SOURCES dds_security_test.cpp DEPS masa::dds LABELS integration TIMEOUT 120)
target_include_directories(dds_security_test PRIVATE "${PROJECT_SOURCE_DIR}/tests/live")
target_compile_definitions(dds_security_test PRIVATE MASA_TEST_HOST="$<TARGET_FILE:masa_test_host>" ROS2_PROBE="$<TARGET_FILE:ros2_probe>")
add_dependencies(dds_security_test masa_test_host ros2_probe)
# The unit test reads idlc's C types of the transport itself.
target_include_directories(dds_unit_test PRIVATE "${CMAKE_BINARY_DIR}/runtime/dds")
add_dependencies(dds_unit_test masa_dds_idl_generate)

# Interop with Fast DDS (Debian libfastrtps-dev + fastddsgen), when installed.
find_package(fastrtps QUIET)
find_package(fastcdr QUIET)
find_program(FASTDDSGEN fastddsgen)
if(fastrtps_FOUND AND fastcdr_FOUND AND FASTDDSGEN)
  set(_fgen "${CMAKE_CURRENT_BINARY_DIR}/fastdds_gen")
  set(_fsrc)
  foreach(t Time Header Float32 DOA Frequencies)
    list(APPEND _fsrc "${_fgen}/${t}.cxx" "${_fgen}/${t}PubSubTypes.cxx")
  endforeach()
  add_custom_command(OUTPUT ${_fsrc}
    COMMAND ${CMAKE_COMMAND} -E make_directory "${_fgen}"
    COMMAND ${FASTDDSGEN} -replace -I "${_idl_dir}" -d "${_fgen}" ${_idl}
    DEPENDS ${_idl} COMMENT "fastddsgen (no -typeobject) for the interop probe")
  add_executable(fastdds_probe fastdds_probe.cpp ${_fsrc})
  target_include_directories(fastdds_probe PRIVATE "${_fgen}")
  target_link_libraries(fastdds_probe PRIVATE fastrtps fastcdr)
  masa_test(dds_fastdds_interop_test SOURCES dds_fastdds_interop_test.cpp DEPS nlohmann_json::nlohmann_json PkgConfig::JACK
            LABELS integration TIMEOUT 120)
  target_include_directories(dds_fastdds_interop_test PRIVATE "${PROJECT_SOURCE_DIR}/tests/live")
  target_compile_definitions(dds_fastdds_interop_test PRIVATE MASA_TEST_HOST="$<TARGET_FILE:masa_test_host>"
                             FASTDDS_PROBE="$<TARGET_FILE:fastdds_probe>")
  add_dependencies(dds_fastdds_interop_test masa_test_host fastdds_probe)
else()
  message(STATUS "Fast DDS interop test skipped: libfastrtps-dev / fastddsgen not installed")
endif()
