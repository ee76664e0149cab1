# Evaluation metrics (pure): STOI/ESTOI (as pystoi 0.4), BSS-eval v3 SDR, SI-SDR, DOA error,
# PESQ (P.862 / P.862.1 / P.862.2).
masa_library(metrics
  SOURCES src/octave_resample.cpp src/stoi.cpp src/bss_eval.cpp src/si_sdr.cpp src/doa_error.cpp
          src/alignment.cpp src/pesq.cpp src/pesq_bark.cpp src/pesq_filters.cpp src/pesq_alignment.cpp
          src/pesq_perceptual.cpp
  DEPS masa::core
  PRIVATE_DEPS masa::dsp Eigen3::Eigen)
# `#pragma omp simd` reductions (no OpenMP runtime): lets the resampler's dot product vectorise.
target_compile_options(masa_metrics PRIVATE -fopenmp-simd)
