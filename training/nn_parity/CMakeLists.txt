# libtorch twins of the engine's Demucs and DemucsMix (same key names as the denoiser), used to
# check the engine (parity test), to write checkpoints in torch's own format for the converter
# test, and to benchmark libtorch against the engine. Built only when libtorch is found
# (training/CMakeLists.txt returns early otherwise).
add_library(masa_demucs_torch STATIC demucs_torch.cpp lstm_mask_torch.cpp)
target_include_directories(masa_demucs_torch PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_options(masa_demucs_torch PRIVATE ${MASA_WARNINGS})
target_link_libraries(masa_demucs_torch PUBLIC masa::enhancement ${TORCH_LIBRARIES})

# Writes a libtorch (zip-format) state_dict with the official keys plus the same tensors as
# safetensors, for the converter test: masa-demucs-torch-checkpoint OUT.th OUT.safetensors [arch].
add_executable(masa-demucs-torch-checkpoint make_checkpoint.cpp)
target_compile_options(masa-demucs-torch-checkpoint PRIVATE ${MASA_WARNINGS})
target_link_libraries(masa-demucs-torch-checkpoint PRIVATE masa_demucs_torch)

if(MASA_BUILD_TESTS)
  masa_test(demucs_torch_parity_tests
    SOURCES parity_test.cpp lstm_mask_parity_test.cpp
    DEPS masa_demucs_torch masa::subprocess
    # These tests need libtorch and take 2–30 s each on a loaded 2-core box (each process loads
    # libtorch).
    LABELS libtorch
    TIMEOUT 120)
  target_compile_definitions(demucs_torch_parity_tests PRIVATE
    MASA_TORCH_CHECKPOINT_TOOL="$<TARGET_FILE:masa-demucs-torch-checkpoint>")
  add_dependencies(demucs_torch_parity_tests masa-demucs-torch-checkpoint)
endif()
if(MASA_BUILD_BENCHMARKS)
  masa_benchmark(bench_demucs_torch SOURCES bench_demucs_torch.cpp DEPS masa_demucs_torch)
endif()
