# Offline runs: a set on one recording with the offline executor (`masa run`, and the runs of
# `masa demo`, `masa eval`, `masa doa-protocol`), or on many, one `masa run` process each.
pkg_check_modules(LIBCRYPTO REQUIRED IMPORTED_TARGET libcrypto)  # the inputs' SHA-256 in the manifest
find_package(Threads REQUIRED)  # batch_run's workers
masa_library(offline
  SOURCES src/offline_run.cpp src/batch_run.cpp
  DEPS masa::runtime masa::audio_io nlohmann_json::nlohmann_json
  PRIVATE_DEPS masa::scenes masa::subprocess spdlog::spdlog PkgConfig::LIBCRYPTO Threads::Threads)
# The manifest names the program that wrote it.
target_compile_definitions(masa_offline PRIVATE MASA_GIT_HASH="${MASA_GIT_HASH}" MASA_VERSION="${PROJECT_VERSION}")
