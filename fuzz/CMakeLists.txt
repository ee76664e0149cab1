# Fuzz targets for the parsers we own (libFuzzer entry points, one file each). With MASA_FUZZ
# (clang; scripts/fuzz.sh configures it) each is a libFuzzer program with ASan and UBSan; in the
# regular build each is replayed by CTest over its seeds and the regression inputs of crashes
# found earlier (fuzz/regressions/TARGET), so a fixed crash stays fixed.
set(MASA_FUZZ_TARGETS)
function(masa_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  if(MASA_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${name} fuzz_${name}.cpp replay_main.cpp)
    set(dirs "${CMAKE_CURRENT_SOURCE_DIR}/seeds/${name}")
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}")
      list(APPEND dirs "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}")
    endif()
    add_test(NAME Fuzz.${name}.ReplaysSeedsAndRegressions COMMAND fuzz_${name} ${dirs})
    set_tests_properties(Fuzz.${name}.ReplaysSeedsAndRegressions PROPERTIES LABELS unit TIMEOUT 120)
  endif()
  target_compile_options(fuzz_${name} PRIVATE ${MASA_WARNINGS})
  target_compile_definitions(fuzz_${name} PRIVATE MASA_SOURCE_DIR="${MASA_SOURCE_DIR}")
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_DEPS})
endfunction()

masa_fuzz_target(safetensors DEPS masa::nn masa::enhancement)
masa_fuzz_target(torch_checkpoint DEPS masa::nn)
masa_fuzz_target(set_yaml DEPS masa::runtime)
masa_fuzz_target(array_yaml DEPS masa::runtime)
masa_fuzz_target(libsvm_model DEPS masa::classification ${MASA_LIBSVM})
target_include_directories(fuzz_libsvm_model PRIVATE "${MASA_LIBSVM_INCLUDE}")
masa_fuzz_target(dds_sample DEPS masa::dds)
# The scene YAML reader (scenes/) and the run-directory readers (report/ and the dashboard's replay).
masa_fuzz_target(scene_yaml DEPS masa::scenes)
masa_fuzz_target(run_topics DEPS masa::report masa::dashboard)

# The smoke run CI does: each parser-level target 10 s under libFuzzer from a fresh corpus with
# a fixed seed (repeatable), built with clang in a folder of its own. The two reader targets
# (scene_yaml, run_topics) would make it compile most of the project with clang (the simulator,
# DDS, the dashboard); they are built and replayed above, and fuzzed by scripts/fuzz.sh, which
# runs the long ones.
if(NOT MASA_FUZZ)
  find_program(MASA_CLANGXX clang++)
  if(MASA_CLANGXX)
    set(smoke "${CMAKE_BINARY_DIR}/fuzz-smoke")
    add_test(NAME Fuzz.SmokeRunUnderLibFuzzer
             COMMAND sh -c "rm -rf '${smoke}/corpus' '${smoke}/crashes' && '${PROJECT_SOURCE_DIR}/scripts/fuzz.sh' 10 safetensors torch_checkpoint set_yaml array_yaml libsvm_model dds_sample"
             WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
    set_tests_properties(Fuzz.SmokeRunUnderLibFuzzer PROPERTIES LABELS slow TIMEOUT 900 RUN_SERIAL TRUE
                         ENVIRONMENT "MASA_FUZZ_BUILD=${smoke};MASA_FUZZ_SEED=1")
  endif()
endif()
