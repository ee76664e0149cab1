#include "fft_plan.hpp"

#include <fftw3.h>

#include <mutex>
#include <new>

#include "masa/dsp/real_fft.hpp"

namespace masa::metrics::detail {

RealFft::RealFft(size_t n, bool in_place) : n_(n) {
  if (in_place) {
    time_ = fftw_alloc_real(2 * (n / 2 + 1));
    freq_ = time_;
  } else {
    time_ = fftw_alloc_real(n);
    freq_ = fftw_alloc_complex(n / 2 + 1);
  }
  if (time_ == nullptr || freq_ == nullptr) throw std::bad_alloc();
  std::lock_guard<std::mutex> lock(masa::dsp::fftw_planner_mutex());
  const int ni = static_cast<int>(n);
  fwd_ = fftw_plan_dft_r2c_1d(ni, time_, static_cast<fftw_complex*>(freq_), FFTW_ESTIMATE);
  inv_ = fftw_plan_dft_c2r_1d(ni, static_cast<fftw_complex*>(freq_), time_, FFTW_ESTIMATE);
}

RealFft::~RealFft() {
  std::lock_guard<std::mutex> lock(masa::dsp::fftw_planner_mutex());
  if (fwd_) fftw_destroy_plan(static_cast<fftw_plan>(fwd_));
  if (inv_) fftw_destroy_plan(static_cast<fftw_plan>(inv_));
  if (freq_ != time_) fftw_free(freq_);
  fftw_free(time_);
}

void RealFft::forward() { fftw_execute(static_cast<fftw_plan>(fwd_)); }
void RealFft::inverse() { fftw_execute(static_cast<fftw_plan>(inv_)); }

}  // namespace masa::metrics::detail
