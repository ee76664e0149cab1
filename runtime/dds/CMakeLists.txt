enable_language(C)
# masa_dds: the DDS transport (Cyclone DDS, ROS 2 naming). C types come from interfaces/idl
# through idlc; the C++ messages are mapped to them here and nowhere else (docs/design.md §3.2 rule 4).
find_package(CycloneDDS REQUIRED)
set(MASA_IDL_DIR "${PROJECT_SOURCE_DIR}/interfaces/idl")
set(MASA_IDL_FILES Time Header Float32 DOA Frequencies JackAudio Tracks Levels SoundClass Quality ProcessStats BruteRequest BruteQualities)
list(TRANSFORM MASA_IDL_FILES PREPEND "${MASA_IDL_DIR}/")
list(TRANSFORM MASA_IDL_FILES APPEND ".idl")
# Pinned to final: appendable would make Cyclone speak XCDR2 only (Fast DDS 2.9 cannot).
idlc_generate(TARGET masa_dds_idl FILES ${MASA_IDL_FILES} INCLUDES "${MASA_IDL_DIR}" DEFAULT_EXTENSIBILITY final)
set(MASA_IDL_DIR "${MASA_IDL_DIR}" PARENT_SCOPE)
set(MASA_IDL_FILES "${MASA_IDL_FILES}" PARENT_SCOPE)

pkg_check_modules(LIBCRYPTO REQUIRED IMPORTED_TARGET libcrypto)
masa_library(dds
  SOURCES src/ros_names.cpp src/type_support.cpp src/transport.cpp src/security.cpp
  DEPS masa::runtime masa::live CycloneDDS::ddsc
  PRIVATE_DEPS masa_dds_idl PkgConfig::LIBCRYPTO ${CMAKE_DL_LIBS})
