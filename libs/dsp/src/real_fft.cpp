#include "masa/dsp/real_fft.hpp"

#include <fftw3.h>

#include <mutex>
#include <new>
#include <type_traits>

namespace masa::dsp {

std::mutex& fftw_planner_mutex() {
  static std::mutex m;
  return m;
}

namespace {
// FFTW's two precisions behind one set of names.
template <class T>
struct Fftw;
template <>
struct Fftw<float> {
  using complex = fftwf_complex;
  using plan = fftwf_plan;
  static float* alloc_real(size_t n) { return fftwf_alloc_real(n); }
  static complex* alloc_complex(size_t n) { return fftwf_alloc_complex(n); }
  static void free(void* p) { fftwf_free(p); }
  static plan r2c(int n, float* in, complex* out) { return fftwf_plan_dft_r2c_1d(n, in, out, FFTW_ESTIMATE); }
  static plan c2r(int n, complex* in, float* out) { return fftwf_plan_dft_c2r_1d(n, in, out, FFTW_ESTIMATE | FFTW_DESTROY_INPUT); }
  static void execute(void* p) { fftwf_execute(static_cast<plan>(p)); }
  static void destroy(void* p) { fftwf_destroy_plan(static_cast<plan>(p)); }
};
template <>
struct Fftw<double> {
  using complex = fftw_complex;
  using plan = fftw_plan;
  static double* alloc_real(size_t n) { return fftw_alloc_real(n); }
  static complex* alloc_complex(size_t n) { return fftw_alloc_complex(n); }
  static void free(void* p) { fftw_free(p); }
  static plan r2c(int n, double* in, complex* out) { return fftw_plan_dft_r2c_1d(n, in, out, FFTW_ESTIMATE); }
  static plan c2r(int n, complex* in, double* out) { return fftw_plan_dft_c2r_1d(n, in, out, FFTW_ESTIMATE | FFTW_DESTROY_INPUT); }
  static void execute(void* p) { fftw_execute(static_cast<plan>(p)); }
  static void destroy(void* p) { fftw_destroy_plan(static_cast<plan>(p)); }
};
}  // namespace

template <class T>
BasicRealFft<T>::BasicRealFft(size_t n, bool in_place) : n_(n) {
  using F = Fftw<T>;
  const std::lock_guard<std::mutex> lock(fftw_planner_mutex());
  if (in_place) {
    time_ = F::alloc_real(2 * (n / 2 + 1));
    freq_ = time_;
  } else {
    time_ = F::alloc_real(n);
    freq_ = F::alloc_complex(n / 2 + 1);
  }
  if (time_ == nullptr || freq_ == nullptr) {
    if (freq_ != time_) F::free(freq_);
    F::free(time_);
    throw std::bad_alloc();
  }
  auto* f = static_cast<typename F::complex*>(freq_);
  fwd_ = F::r2c(static_cast<int>(n), time_, f);
  inv_ = F::c2r(static_cast<int>(n), f, time_);
}

template <class T>
BasicRealFft<T>::~BasicRealFft() {
  using F = Fftw<T>;
  const std::lock_guard<std::mutex> lock(fftw_planner_mutex());
  if (fwd_ != nullptr) F::destroy(fwd_);
  if (inv_ != nullptr) F::destroy(inv_);
  if (freq_ != time_) F::free(freq_);
  F::free(time_);
}

template <class T>
void BasicRealFft<T>::forward() {
  Fftw<T>::execute(fwd_);
}

template <class T>
void BasicRealFft<T>::inverse() {
  Fftw<T>::execute(inv_);
}

template class BasicRealFft<float>;
template class BasicRealFft<double>;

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
