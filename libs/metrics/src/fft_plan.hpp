#pragma once
// libs/metrics computes in double precision: its FFT is the project's one real FFT (libs/dsp).
#include "masa/dsp/real_fft.hpp"

namespace masa::metrics::detail {

using RealFft = dsp::RealFftDouble;

}  // namespace masa::metrics::detail
