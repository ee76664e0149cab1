#pragma once
// Double-precision real FFTs through FFTW (private to libs/metrics). Planning is guarded by a
// mutex because FFTW's planner is not thread-safe; execution is not.
#include <complex>
#include <cstddef>
#include <vector>

namespace masa::metrics::detail {

class RealFft {
 public:
  // in_place: freq() shares time()'s buffer (forward() overwrites the input). FFTW_ESTIMATE
  // picks a much faster plan in place at large sizes (2^18: about half the time).
  explicit RealFft(size_t n, bool in_place = false);
  ~RealFft();
  RealFft(const RealFft&) = delete;
  RealFft& operator=(const RealFft&) = delete;

  size_t size() const { return n_; }
  // time[0..n) → freq[0..n/2]; time is the input buffer (overwritten only by inverse(), or by
  // forward() in place).
  double* time() { return time_; }
  std::complex<double>* freq() { return reinterpret_cast<std::complex<double>*>(freq_); }
  void forward();
  // freq → time, unnormalised (FFTW convention: the result is n times the inverse).
  void inverse();

 private:
  size_t n_;
  double* time_ = nullptr;
  void* freq_ = nullptr;  // fftw_complex*
  void* fwd_ = nullptr;   // fftw_plan
  void* inv_ = nullptr;
};

}  // namespace masa::metrics::detail
