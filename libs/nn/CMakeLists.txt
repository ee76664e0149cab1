pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
set(nn_sources src/safetensors.cpp src/gemm.cpp src/gemm_kernel_generic.cpp src/layers.cpp
    src/torch_checkpoint.cpp src/pickle.cpp)
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag("-mavx2 -mfma" MASA_NN_COMPILER_AVX2)
if(MASA_NN_COMPILER_AVX2 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  list(APPEND nn_sources src/gemm_kernel_avx2.cpp)
  # Only this file gets AVX2 code; gemm.cpp calls it after checking the CPU at run time.
  set_source_files_properties(src/gemm_kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  set(nn_avx2 ON)
  check_cxx_compiler_flag("-mavx512f -mavx512dq -mavx512vl -mavx512bw" MASA_NN_COMPILER_AVX512)
  if(MASA_NN_COMPILER_AVX512)
    list(APPEND nn_sources src/gemm_kernel_avx512.cpp)
    # GCC 12 reports a false maybe-uninitialized inside its own avx512fintrin.h via Eigen.
    set_source_files_properties(src/gemm_kernel_avx512.cpp PROPERTIES
      COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512vl;-mavx512bw;-mavx2;-mfma;-Wno-maybe-uninitialized")
    set(nn_avx512 ON)
  endif()
endif()
masa_library(nn
  SOURCES ${nn_sources}
  DEPS Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json PkgConfig::LIBZIP)
if(nn_avx2)
  target_compile_definitions(masa_nn PRIVATE MASA_NN_HAVE_AVX2)
endif()
if(nn_avx512)
  target_compile_definitions(masa_nn PRIVATE MASA_NN_HAVE_AVX512)
endif()
