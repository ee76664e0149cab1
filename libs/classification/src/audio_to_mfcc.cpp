#include "masa/classification/audio_to_mfcc.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace masa::classification {
namespace {
constexpr double kFsp = 200.0 / 3.0;  // Hz per mel in the linear part
constexpr double kMinLogHz = 1000.0;
constexpr double kMinLogMel = kMinLogHz / kFsp;  // 15
const double kLogStep = std::log(6.4) / 27.0;
constexpr double kAmin = 1e-10;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("MFCC parameters: " + what);
}
}  // namespace

void validate(const MfccParams& p) {
  require(p.sample_rate >= 8000 && p.sample_rate <= 384000, "sample_rate must be 8000..384000 Hz");
  require(p.n_fft >= 16 && p.n_fft <= 65536 && p.n_fft % 2 == 0, "n_fft must be even, 16..65536");
  require(p.hop >= 1, "hop must be >= 1 sample");
  require(p.n_mels >= 1 && p.n_mels <= 1024, "n_mels must be 1..1024");
  require(p.n_mfcc >= 1 && p.n_mfcc <= p.n_mels, "n_mfcc must be 1..n_mels");
  const double fmax = p.fmax > 0 ? p.fmax : p.sample_rate / 2.0;
  require(p.fmin >= 0 && p.fmin < fmax && fmax <= p.sample_rate / 2.0, "need 0 <= fmin < fmax <= sample_rate/2");
}

double hz_to_mel_slaney(double hz) {
  if (hz < kMinLogHz) return hz / kFsp;
  return kMinLogMel + std::log(hz / kMinLogHz) / kLogStep;
}

double mel_to_hz_slaney(double mel) {
  if (mel < kMinLogMel) return mel * kFsp;
  return kMinLogHz * std::exp(kLogStep * (mel - kMinLogMel));
}

std::vector<MelBand> mel_filterbank(const MfccParams& p) {
  validate(p);
  const int bins = p.n_fft / 2 + 1;
  const double fmax = p.fmax > 0 ? p.fmax : p.sample_rate / 2.0;
  const double m0 = hz_to_mel_slaney(p.fmin), m1 = hz_to_mel_slaney(fmax);
  std::vector<double> f(static_cast<size_t>(p.n_mels) + 2);
  for (size_t i = 0; i < f.size(); ++i)
    f[i] = mel_to_hz_slaney(m0 + (m1 - m0) * static_cast<double>(i) / static_cast<double>(f.size() - 1));
  std::vector<MelBand> bank(static_cast<size_t>(p.n_mels));
  for (size_t m = 0; m < bank.size(); ++m) {
    const double lo = f[m], mid = f[m + 1], hi = f[m + 2];
    const double enorm = 2.0 / (hi - lo);
    int first = -1;
    std::vector<float> w;
    for (int k = 0; k < bins; ++k) {
      const double fk = static_cast<double>(k) * p.sample_rate / p.n_fft;
      const double lower = (fk - lo) / (mid - lo);
      const double upper = (hi - fk) / (hi - mid);
      const double v = std::max(0.0, std::min(lower, upper));
      if (v > 0) {
        if (first < 0) first = k;
        // Zeros between the first and last non-zero bin cannot occur for a triangle.
        w.push_back(static_cast<float>(v * enorm));
      }
    }
    bank[m].first_bin = first < 0 ? 0 : first;
    bank[m].weights = std::move(w);
  }
  return bank;
}

AudioToMfcc::AudioToMfcc() = default;
AudioToMfcc::~AudioToMfcc() = default;

void AudioToMfcc::configure(const MfccParams& p, size_t signal_samples) {
  validate(p);
  if (signal_samples == 0) throw std::invalid_argument("MFCC: the signal must have at least one sample");
  p_ = p;
  signal_samples_ = signal_samples;
  frames_ = 1 + signal_samples / static_cast<size_t>(p.hop);
  bank_ = mel_filterbank(p);
  const size_t n = static_cast<size_t>(p.n_fft), bins = n / 2 + 1;
  window_.resize(n);
  for (size_t i = 0; i < n; ++i)  // periodic Hann (scipy get_window('hann', n, fftbins=True))
    window_[i] = static_cast<float>(0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n)));
  const size_t M = static_cast<size_t>(p.n_mels), C = static_cast<size_t>(p.n_mfcc);
  dct_.resize(C * M);
  for (size_t c = 0; c < C; ++c) {
    const double scale = c == 0 ? std::sqrt(1.0 / static_cast<double>(M)) : std::sqrt(2.0 / static_cast<double>(M));
    for (size_t m = 0; m < M; ++m)
      dct_[c * M + m] = scale * std::cos(std::numbers::pi * static_cast<double>(c) * (2.0 * static_cast<double>(m) + 1.0) /
                                         (2.0 * static_cast<double>(M)));
  }
  mel_db_.assign(frames_ * M, 0.0);
  power_.assign(bins, 0.0f);
  fft_ = std::make_unique<dsp::RealFft>(n);
}

void AudioToMfcc::compute(std::span<const float> x, std::span<float> out) {
  if (x.size() != signal_samples_ || out.size() != feature_count())
    throw std::invalid_argument("MFCC: signal or output size differs from configure()");
  const long n = p_.n_fft, half = n / 2, len = static_cast<long>(signal_samples_);
  const size_t bins = static_cast<size_t>(half) + 1, M = static_cast<size_t>(p_.n_mels), C = static_cast<size_t>(p_.n_mfcc);
  float* in = fft_->time();
  const std::complex<float>* spec = fft_->freq();
  double max_db = -1e300;
  for (size_t t = 0; t < frames_; ++t) {
    const long start = static_cast<long>(t) * p_.hop - half;  // centred frames, zero padding
    for (long i = 0; i < n; ++i) {
      const long j = start + i;
      in[i] = (j >= 0 && j < len) ? x[static_cast<size_t>(j)] * window_[static_cast<size_t>(i)] : 0.0f;
    }
    fft_->forward();
    for (size_t k = 0; k < bins; ++k) power_[k] = spec[k].real() * spec[k].real() + spec[k].imag() * spec[k].imag();
    double* row = mel_db_.data() + t * M;
    for (size_t m = 0; m < M; ++m) {
      const MelBand& b = bank_[m];
      double s = 0.0;
      for (size_t i = 0; i < b.weights.size(); ++i) s += static_cast<double>(b.weights[i]) * power_[static_cast<size_t>(b.first_bin) + i];
      const double db = 10.0 * std::log10(std::max(kAmin, s));  // ref = 1
      row[m] = db;
      max_db = std::max(max_db, db);
    }
  }
  if (p_.top_db > 0) {
    const double floor_db = max_db - p_.top_db;
    for (double& v : mel_db_) v = std::max(v, floor_db);
  }
  for (size_t t = 0; t < frames_; ++t) {
    const double* row = mel_db_.data() + t * M;
    for (size_t c = 0; c < C; ++c) {
      const double* d = dct_.data() + c * M;
      double s = 0.0;
      for (size_t m = 0; m < M; ++m) s += d[m] * row[m];
      out[c * frames_ + t] = static_cast<float>(s);
    }
  }
}

}  // namespace masa::classification
