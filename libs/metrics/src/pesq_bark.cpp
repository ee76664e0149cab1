// PESQ's Bark bands (the band tables of P.862) and the per-frame power and loudness mappings.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "pesq_internal.hpp"

namespace masa::metrics::pesq_internal {

namespace {

// Both rates use 31.25 Hz bins, so the 8 kHz bands are the 16 kHz ones up to band 40; band 41
// ends the 8 kHz table at 4 kHz and is wider at 16 kHz, where 7 more bands follow.
constexpr size_t kShared = 41;

constexpr std::array<int, kShared> kSharedBins = {1, 1, 1, 1, 1, 1, 1, 1, 2, 1, 1, 1, 1, 1, 2, 1, 1, 2, 2, 2, 2,
                                                  2, 2, 2, 2, 3, 3, 3, 3, 4, 3, 4, 5, 4, 5, 6, 6, 7, 8, 9, 9};

constexpr std::array<double, kShared> kSharedCorrection = {
    100.000000, 99.999992, 100.000000, 100.000008, 100.000008, 100.000015, 99.999992, 99.999969, 50.000027,
    100.000000, 99.999969, 100.000015, 99.999947,  100.000061, 53.047077,  110.000046, 117.991989, 65.000000,
    68.760147,  69.999931, 71.428818,  75.000038,  76.843384,  80.968781,  88.646126,  63.864388,  68.155350,
    72.547775,  75.584831, 58.379192,  80.950836,  64.135651,  54.384785,  73.821884,  64.437073,  59.176456,
    65.521278,  61.399822, 58.144047,  57.004543,  64.126297};

constexpr std::array<double, 49> kCentreBark = {
    0.078672,  0.316341,  0.636559,  0.961246,  1.290450,  1.624217,  1.962597,  2.305636,  2.653383,  3.005889,
    3.363201,  3.725371,  4.092449,  4.464486,  4.841533,  5.223642,  5.610866,  6.003256,  6.400869,  6.803755,
    7.211971,  7.625571,  8.044611,  8.469146,  8.899232,  9.334927,  9.776288,  10.223374, 10.676242, 11.134952,
    11.599563, 12.070135, 12.546731, 13.029408, 13.518232, 14.013264, 14.514566, 15.022202, 15.536238, 16.056736,
    16.583761, 17.117382, 17.657663, 18.204674, 18.758478, 19.319147, 19.886751, 20.461355, 21.043034};

constexpr std::array<double, 49> kWidthBark = {
    0.157344, 0.317994, 0.322441, 0.326934, 0.331474, 0.336061, 0.340697, 0.345381, 0.350114, 0.354897,
    0.359729, 0.364611, 0.369544, 0.374529, 0.379565, 0.384653, 0.389794, 0.394989, 0.400236, 0.405538,
    0.410894, 0.416306, 0.421773, 0.427297, 0.432877, 0.438514, 0.444209, 0.449962, 0.455774, 0.461645,
    0.467577, 0.473569, 0.479621, 0.485736, 0.491912, 0.498151, 0.504454, 0.510819, 0.517250, 0.523745,
    0.530308, 0.536934, 0.543629, 0.550390, 0.557220, 0.564119, 0.571085, 0.578125, 0.585232};

constexpr std::array<double, 49> kThreshold = {
    51286152.0, 2454709.5, 70794.59375, 4897.788574, 1174.897705, 389.045166, 104.712860, 45.708820, 17.782795,
    9.772372,   4.897789,  3.090296,    1.905461,    1.258925,    0.977237,   0.724436,   0.562341,  0.457088,
    0.389045,   0.331131,  0.295121,    0.269153,    0.257040,    0.251189,   0.251189,   0.251189,  0.251189,
    0.263027,   0.288403,  0.309030,    0.338844,    0.371535,    0.398107,   0.436516,   0.467735,  0.489779,
    0.501187,   0.501187,  0.512861,    0.524807,    0.524807,    0.524807,   0.512861,   0.478630,  0.426580,
    0.371535,   0.363078,  0.416869,    0.537032};

constexpr double kLoudnessScale = 1.866055e-1;  // Sl, the same at both rates

BandModel build(std::span<const int> last_bins, std::span<const double> last_correction, double power_scale,
                long frame) {
  BandModel m;
  const size_t n = kShared + last_bins.size();
  m.bins.assign(kSharedBins.begin(), kSharedBins.end());
  m.bins.insert(m.bins.end(), last_bins.begin(), last_bins.end());
  m.correction.assign(kSharedCorrection.begin(), kSharedCorrection.end());
  m.correction.insert(m.correction.end(), last_correction.begin(), last_correction.end());
  m.exponent.resize(n);
  m.prefactor.resize(n);
  for (size_t b = 0; b < n; ++b) {
    // Zwicker's exponent 0.23, raised below 4 Bark where loudness grows faster with level.
    const double h = kCentreBark[b] < 4.0 ? std::min(6.0 / (kCentreBark[b] + 2.0), 2.0) : 1.0;
    m.exponent[b] = 0.23 * std::pow(h, 0.15);
    m.prefactor[b] = kLoudnessScale * std::pow(kThreshold[b] / 0.5, m.exponent[b]);
  }
  // The vectors' buffers do not move when the model is returned, so the view stays valid.
  m.table = pesq_stages::BarkTable{m.bins,
                                   std::span<const double>(kCentreBark.data(), n),
                                   std::span<const double>(kWidthBark.data(), n),
                                   m.correction,
                                   std::span<const double>(kThreshold.data(), n),
                                   power_scale,
                                   kLoudnessScale,
                                   static_cast<int>(frame)};
  return m;
}

}  // namespace

const BandModel& band_model(int rate) {
  if (rate == 8000) {
    static const int bins[] = {11};
    static const double corr[] = {59.248363};
    static const BandModel m = build(bins, corr, 2.764344e-5, 256);
    return m;
  }
  if (rate == 16000) {
    static const int bins[] = {12, 12, 15, 16, 18, 21, 25, 20};
    static const double corr[] = {54.311001, 61.114979, 55.077751, 56.849335,
                                  55.628868, 53.137054, 54.985844, 79.546974};
    // Sp is a quarter of the 8 kHz one: the frame (and so the FFT's power) is twice as long.
    static const BandModel m = build(bins, corr, 6.910853e-6, 512);
    return m;
  }
  throw MetricError("pesq: unsupported sample rate " + std::to_string(rate) + " Hz (8000 or 16000 Hz)");
}

void BandModel::power(const double* bin_power, double* out) const {
  // The DC bin counts as zero power; it still belongs to band 0.
  size_t k = 0;
  for (size_t b = 0; b < bins.size(); ++b) {
    double sum = 0.0;
    for (int i = 0; i < bins[b]; ++i, ++k) sum += k == 0 ? 0.0 : bin_power[k];
    out[b] = sum * correction[b] * table.power_scale;
  }
}

void BandModel::loudness(const double* power, double* out) const {
  for (size_t b = 0; b < bins.size(); ++b) {
    const double thr = table.threshold[b];
    out[b] = power[b] > thr ? prefactor[b] * (std::pow(0.5 + 0.5 * power[b] / thr, exponent[b]) - 1.0) : 0.0;
  }
}

}  // namespace masa::metrics::pesq_internal

namespace masa::metrics::pesq_stages {

const BarkTable& bark_table(int rate) { return pesq_internal::band_model(rate).table; }

std::vector<double> bark_power(std::span<const double> bin_power, int rate) {
  const auto& m = pesq_internal::band_model(rate);
  if (bin_power.size() != static_cast<size_t>(m.table.frame / 2))
    throw MetricError("pesq: bark_power needs " + std::to_string(m.table.frame / 2) + " bin powers at " +
                      std::to_string(rate) + " Hz, got " + std::to_string(bin_power.size()));
  std::vector<double> out(m.bins.size());
  m.power(bin_power.data(), out.data());
  return out;
}

std::vector<double> loudness(std::span<const double> power, int rate) {
  const auto& m = pesq_internal::band_model(rate);
  if (power.size() != m.bins.size())
    throw MetricError("pesq: loudness needs " + std::to_string(m.bins.size()) + " band powers at " +
                      std::to_string(rate) + " Hz, got " + std::to_string(power.size()));
  std::vector<double> out(m.bins.size());
  m.loudness(power.data(), out.data());
  return out;
}

}  // namespace masa::metrics::pesq_stages
