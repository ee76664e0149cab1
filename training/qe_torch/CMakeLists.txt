# libtorch twin of the engine's QE-S quality estimator (libs/quality_estimation), for training and
# for the parity test. Built only when libtorch is found (training/CMakeLists.txt returns early).
add_library(masa_qe_torch STATIC qe_torch.cpp)
target_include_directories(masa_qe_torch PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_options(masa_qe_torch PRIVATE ${MASA_WARNINGS})
target_link_libraries(masa_qe_torch PUBLIC masa::quality_estimation ${TORCH_LIBRARIES})

if(MASA_BUILD_TESTS)
  masa_test(qe_torch_parity_tests
    SOURCES qe_parity_test.cpp
    DEPS masa_qe_torch
    # One label (see training/nn_parity): each process loads libtorch, a few seconds on 2 cores.
    LABELS libtorch
    TIMEOUT 120)
endif()
