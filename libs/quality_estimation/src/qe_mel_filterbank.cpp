// The QE-S mel filterbank, written from torchaudio.functional.melscale_fbanks' definition
// (HTK scale, norm=None) so that a model trained with torchaudio features would also run here.
// Computed in double; torchaudio works in float32, which differs by ~1e-7 relative.
#include <algorithm>
#include <cmath>

#include "masa/quality_estimation/qe_small.hpp"

namespace masa::quality {

namespace {
double hz_to_mel_htk(double hz) { return 2595.0 * std::log10(1.0 + hz / 700.0); }
double mel_to_hz_htk(double mel) { return 700.0 * (std::pow(10.0, mel / 2595.0) - 1.0); }
}  // namespace

std::vector<float> qe_mel_filterbank() {
  constexpr double f_min = 0.0, f_max = kQeSampleRate / 2.0;
  const double m_min = hz_to_mel_htk(f_min), m_max = hz_to_mel_htk(f_max);
  // n_mels + 2 corner frequencies equally spaced in mel; band b rises from f[b] to f[b+1] and
  // falls to f[b+2].
  std::vector<double> f(kQeMels + 2);
  for (int i = 0; i < kQeMels + 2; ++i) {
    f[static_cast<size_t>(i)] = mel_to_hz_htk(m_min + (m_max - m_min) * i / (kQeMels + 1));
  }
  std::vector<float> fb(static_cast<size_t>(kQeMels) * kQeBins, 0.0f);
  for (int b = 0; b < kQeMels; ++b) {
    const double lo = f[static_cast<size_t>(b)], mid = f[static_cast<size_t>(b) + 1], hi = f[static_cast<size_t>(b) + 2];
    for (int k = 0; k < kQeBins; ++k) {
      // Bin frequencies as torch.linspace(0, sample_rate // 2, n_freqs).
      const double hz = f_max * k / (kQeBins - 1);
      const double down = (hz - lo) / (mid - lo), up = (hi - hz) / (hi - mid);
      fb[static_cast<size_t>(b) * kQeBins + k] = static_cast<float>(std::max(0.0, std::min(down, up)));
    }
  }
  return fb;
}

}  // namespace masa::quality
