#pragma once
// The project's one real FFT: FFTW (FFTW_ESTIMATE, so plans, and hence results, are the same on
// every run) of one size, in single or double precision, with plan-owned, SIMD-aligned
// buffers. Plans are made in the constructor (configure time) and destroyed in the destructor,
// both under fftw_planner_mutex(): FFTW's planner is not thread-safe, executing plans is, so
// objects on different threads may run at once. forward() and inverse() allocate nothing.
// No other file of the project calls fftw*_plan_* (.ci/check_fftw_plans.sh).
#include <complex>
#include <cstddef>
#include <mutex>
#include <type_traits>

namespace masa::dsp {

// The one lock around FFTW's planner for the whole process.
std::mutex& fftw_planner_mutex();

template <class T>
class BasicRealFft {
  static_assert(std::is_same_v<T, float> || std::is_same_v<T, double>, "float or double");

 public:
  // in_place: freq() shares time()'s buffer (forward() overwrites the input); FFTW_ESTIMATE
  // picks a much faster plan in place at large sizes (2^18: about half the time).
  explicit BasicRealFft(size_t n, bool in_place = false);
  ~BasicRealFft();
  BasicRealFft(const BasicRealFft&) = delete;
  BasicRealFft& operator=(const BasicRealFft&) = delete;

  size_t size() const { return n_; }
  size_t bins() const { return n_ / 2 + 1; }
  T* time() { return time_; }
  std::complex<T>* freq() { return reinterpret_cast<std::complex<T>*>(freq_); }
  void forward();  // time() -> freq()
  void inverse();  // freq() -> time(), unscaled (multiply by 1/n yourself); destroys freq()

 private:
  size_t n_;
  T* time_ = nullptr;
  void* freq_ = nullptr;  // fftw(f)_complex*
  void* fwd_ = nullptr;   // fftw(f)_plan
  void* inv_ = nullptr;
};

extern template class BasicRealFft<float>;
extern template class BasicRealFft<double>;
using RealFft = BasicRealFft<float>;
using RealFftDouble = BasicRealFft<double>;

// Smallest n' >= n of the form 2^a 3^b 5^c (fast sizes for FFTW).
size_t fast_fft_size(size_t n);
size_t next_pow2(size_t n);

}  // namespace masa::dsp
