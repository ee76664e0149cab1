# Helpers that keep every target built the same way.

set(MASA_WARNINGS -Wall -Wextra -Wpedantic -Wnon-virtual-dtor)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND MASA_WARNINGS -Wshadow=local)  # GCC's spelling; clang (the fuzz build) has no "=local"
endif()
if(MASA_WERROR)
  list(APPEND MASA_WARNINGS -Werror)
endif()

# add_subdirectory() for every child of DIR that has a CMakeLists.txt, in name order.
function(masa_add_subdirectories dir)
  file(GLOB children RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}/${dir}" "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*")
  list(SORT children)
  foreach(child IN LISTS children)
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${child}/CMakeLists.txt")
      add_subdirectory("${dir}/${child}")
    endif()
  endforeach()
endfunction()

# masa_library(NAME SOURCES ... [DEPS ...]): a static library masa_NAME with include/ public.
function(masa_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(masa_${name} STATIC ${ARG_SOURCES})
  add_library(masa::${name} ALIAS masa_${name})
  target_include_directories(masa_${name} PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
  target_compile_options(masa_${name} PRIVATE ${MASA_WARNINGS})
  target_link_libraries(masa_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

# masa_test(NAME SOURCES ... [DEPS ...] [LABELS ...] [TIMEOUT s]): one GoogleTest binary whose
# tests are discovered into CTest with the given labels (unit, integration, slow, needs_jack).
function(masa_test name)
  cmake_parse_arguments(ARG "RUN_SERIAL" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${MASA_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE MASA_SOURCE_DIR="${MASA_SOURCE_DIR}")
  # RUN_SERIAL: nothing else runs beside it (real-time runs on a 2-core machine).
  set(serial FALSE)
  if(ARG_RUN_SERIAL)
    set(serial TRUE)
  endif()
  # Several labels: the list's separators escaped, or gtest_discover_tests would read the
  # second label as a property name.
  string(REPLACE ";" "\\;" labels "${ARG_LABELS}")
  gtest_discover_tests(${name}
    WORKING_DIRECTORY "${CMAKE_BINARY_DIR}"
    PROPERTIES LABELS "${labels}" TIMEOUT ${ARG_TIMEOUT}
               ENVIRONMENT "MASA_DATA_DIR=${MASA_SOURCE_DIR}" RUN_SERIAL ${serial}
    DISCOVERY_TIMEOUT 60)
endfunction()

# masa_benchmark(NAME SOURCES ... [DEPS ...]): a Google Benchmark program.
function(masa_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${MASA_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark benchmark::benchmark_main)
  target_compile_definitions(${name} PRIVATE MASA_SOURCE_DIR="${MASA_SOURCE_DIR}")
endfunction()
