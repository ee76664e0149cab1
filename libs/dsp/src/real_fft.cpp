#include "masa/dsp/real_fft.hpp"

#include <fftw3.h>

#include <mutex>
#include <new>

namespace masa::dsp {

std::mutex& fftw_planner_mutex() {
  static std::mutex m;
  return m;
}

RealFft::RealFft(size_t n) : n_(n) {
  std::lock_guard<std::mutex> lock(fftw_planner_mutex());
  time_ = fftwf_alloc_real(n);
  auto* f = fftwf_alloc_complex(n / 2 + 1);
  freq_ = f;
  if (time_ == nullptr || f == nullptr) throw std::bad_alloc();
  fwd_ = fftwf_plan_dft_r2c_1d(static_cast<int>(n), time_, f, FFTW_ESTIMATE);
  inv_ = fftwf_plan_dft_c2r_1d(static_cast<int>(n), f, time_, FFTW_ESTIMATE | FFTW_DESTROY_INPUT);
}

RealFft::~RealFft() {
  std::lock_guard<std::mutex> lock(fftw_planner_mutex());
  fftwf_destroy_plan(static_cast<fftwf_plan>(fwd_));
  fftwf_destroy_plan(static_cast<fftwf_plan>(inv_));
  fftwf_free(time_);
  fftwf_free(freq_);
}

void RealFft::forward() { fftwf_execute(static_cast<fftwf_plan>(fwd_)); }
void RealFft::inverse() { fftwf_execute(static_cast<fftwf_plan>(inv_)); }

size_t next_pow2(size_t n) {
  size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

size_t fast_fft_size(size_t n) {
  if (n <= 1) return 1;
  size_t best = next_pow2(n);
  for (size_t p5 = 1; p5 < best; p5 *= 5)
    for (size_t p35 = p5; p35 < best; p35 *= 3)
      for (size_t p = p35; p < best; p *= 2)
        if (p >= n && p < best) best = p;
  return best;
}

}  // namespace masa::dsp
