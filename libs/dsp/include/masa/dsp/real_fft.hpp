#pragma once
// A real FFT of one size through FFTW (single precision, FFTW_ESTIMATE so plans, and hence
// results, are the same on every run), with plan-owned buffers. FFTW's planner is not
// thread-safe (plan creation and destruction share global state), so every plan of the process
// is made and destroyed under fftw_planner_mutex(): code that plans FFTW itself takes it too.
#include <complex>
#include <cstddef>
#include <mutex>

namespace masa::dsp {

// The one lock around FFTW's planner (fftwf_plan_*, fftwf_destroy_plan, and the double-precision
// calls alike), for the whole process.
std::mutex& fftw_planner_mutex();

class RealFft {
 public:
  explicit RealFft(size_t n);
  ~RealFft();
  RealFft(const RealFft&) = delete;
  RealFft& operator=(const RealFft&) = delete;

  size_t size() const { return n_; }
  size_t bins() const { return n_ / 2 + 1; }
  float* time() { return time_; }
  std::complex<float>* freq() { return reinterpret_cast<std::complex<float>*>(freq_); }
  void forward();  // time() -> freq()
  void inverse();  // freq() -> time(), unscaled (multiply by 1/n yourself); destroys freq()

 private:
  size_t n_;
  float* time_ = nullptr;
  void* freq_ = nullptr;  // fftwf_complex*
  void* fwd_ = nullptr;   // fftwf_plan
  void* inv_ = nullptr;
};

// Smallest n' >= n of the form 2^a 3^b 5^c (fast sizes for FFTW).
size_t fast_fft_size(size_t n);
size_t next_pow2(size_t n);

}  // namespace masa::dsp
