cmake_minimum_required(VERSION 3.25)
project(masa VERSION 0.1.0 LANGUAGES CXX)

# Release unless told otherwise: the product runs in real time on one core.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MASA_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(MASA_BUILD_TESTS "Build the GoogleTest suites" ON)
option(MASA_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(MASA_BUILD_TRAINING "Build masa-train when libtorch is found" ON)
option(MASA_DASHBOARD_PAGE "Embed the dashboard's browser page (its uPlot comes from npm: scripts/setup.sh); OFF builds from Debian packages alone" ON)
option(MASA_FUZZ "Build fuzz/ as libFuzzer programs with ASan + UBSan (clang; see scripts/fuzz.sh)" OFF)
# The sanitizer tiers (scripts/sanitizers.sh): address = ASan + UBSan, thread = TSan.
set(MASA_SANITIZE "" CACHE STRING "Build everything with sanitizers: address (ASan + UBSan) or thread (TSan)")
if(MASA_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
elseif(MASA_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT MASA_SANITIZE STREQUAL "")
  message(FATAL_ERROR "MASA_SANITIZE='${MASA_SANITIZE}': expected address, thread or nothing")
endif()
if(MASA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MASA_FUZZ needs clang (libFuzzer): CXX=clang++ cmake -DMASA_FUZZ=ON ...")
  endif()
  # Coverage for libFuzzer in every library the targets link; the sanitizers catch what a crash would not.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_SOURCE_DIR}/cmake")
include(MasaTargets)
include(MasaDependencies)

# Where the running program finds configs/ and models/ unless MASA_DATA_DIR says otherwise.
set(MASA_SOURCE_DIR "${CMAKE_SOURCE_DIR}")
# The commit built, for `masa --version` and the manifest of every run.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY "${CMAKE_SOURCE_DIR}"
                OUTPUT_VARIABLE MASA_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT MASA_GIT_HASH)
  set(MASA_GIT_HASH "unknown")
endif()

enable_testing()

# Every folder with a CMakeLists.txt joins the build: new libraries, agents and tests need no
# edit here, so parallel work does not collide on this file.
masa_add_subdirectories(libs)
add_subdirectory(runtime)
add_subdirectory(agents)
# What the masa command's subcommands are made of, one library each (apps/masa only parses options).
add_subdirectory(scenes)
add_subdirectory(offline)
add_subdirectory(evaluation)
add_subdirectory(report)
add_subdirectory(dashboard)
add_subdirectory(apps)
if(MASA_BUILD_TRAINING)
  add_subdirectory(training)
endif()
if(MASA_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(MASA_BUILD_TESTS OR MASA_FUZZ)
  add_subdirectory(fuzz)
endif()
if(MASA_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
