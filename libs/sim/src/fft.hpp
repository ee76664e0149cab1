#pragma once
// A real FFT of one size through FFTW (single precision, FFTW_ESTIMATE so plans, and hence
// results, are the same on every run). Plan creation is serialised: FFTW's planner is not
// thread-safe and callers may use the simulator from several threads.
#include <complex>
#include <cstddef>

namespace masa::sim::detail {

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
  void inverse();  // freq() -> time(), unscaled (multiply by 1/n yourself)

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

}  // namespace masa::sim::detail
