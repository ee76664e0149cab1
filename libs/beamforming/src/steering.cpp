#include "masa/beamforming/steering.hpp"

#include "masa/core/angles.hpp"

namespace masa::beamforming {

void SteeringTable::configure(const ArrayGeometry& array, int fft_size, double sample_rate) {
  array_ = array;
  mics_ = array.mic_count();
  fft_size_ = fft_size;
  bins_ = fft_size / 2 + 1;
  sample_rate_ = sample_rate;
  delays_.assign(static_cast<size_t>(mics_), 0.0);
  table_.assign(static_cast<size_t>(mics_) * static_cast<size_t>(bins_), {1.0f, 0.0f});
  steer(0.0);
}

void SteeringTable::steer(double theta_deg) {
  theta_deg_ = theta_deg;
  const double t0 = array_.arrival_time(0, theta_deg);
  for (int m = 0; m < mics_; ++m) {
    const double tau = array_.arrival_time(m, theta_deg) - t0;
    delays_[static_cast<size_t>(m)] = tau;
    // Phase per bin; a double-precision rotation, re-seeded every 64 bins, is exact to ~1e-14
    // and ~20x cheaper than one sincos per bin.
    const double step = -2.0 * kPi * sample_rate_ / fft_size_ * tau;
    const std::complex<double> rot = std::polar(1.0, step);
    std::complex<double> w{1.0, 0.0};
    std::complex<float>* row = table_.data() + static_cast<size_t>(m) * static_cast<size_t>(bins_);
    for (int k = 0; k < bins_; ++k) {
      if (k % 64 == 0) w = std::polar(1.0, step * k);
      row[k] = std::complex<float>(w);
      w *= rot;
    }
  }
}

}  // namespace masa::beamforming
