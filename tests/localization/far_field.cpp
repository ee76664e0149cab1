#include "far_field.hpp"

#include <cmath>
#include <random>

#include "masa/core/angles.hpp"

namespace masa::test {

namespace {
constexpr double kFs = 48000.0;
constexpr int kHalfTaps = 32;
}  // namespace

std::vector<float> white_noise(double seconds, double rms, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, static_cast<float>(rms));
  std::vector<float> x(static_cast<size_t>(seconds * kFs));
  for (float& v : x) v = g(rng);
  return x;
}

std::vector<float> bursty_noise(double seconds, double on_s, double off_s, double rms, uint32_t seed, double start_offset_s) {
  std::vector<float> x = white_noise(seconds, rms, seed);
  const double period = on_s + off_s, edge = std::min(0.02, on_s / 4);
  for (size_t n = 0; n < x.size(); ++n) {
    double t = std::fmod(static_cast<double>(n) / kFs + period - std::fmod(start_offset_s, period), period);
    double g = 0.0;
    if (t < on_s) {
      g = 1.0;
      if (t < edge) g = 0.5 - 0.5 * std::cos(kPi * t / edge);
      if (on_s - t < edge) g = 0.5 - 0.5 * std::cos(kPi * (on_s - t) / edge);
    }
    x[n] = static_cast<float>(x[n] * g);
  }
  return x;
}

std::vector<float> tone_complex(double seconds, const std::vector<double>& freqs_hz, double rms) {
  std::vector<float> x(static_cast<size_t>(seconds * kFs));
  const double a = rms * std::sqrt(2.0 / static_cast<double>(freqs_hz.size()));
  for (size_t n = 0; n < x.size(); ++n) {
    double v = 0.0;
    for (size_t k = 0; k < freqs_hz.size(); ++k) v += a * std::sin(2 * kPi * freqs_hz[k] * static_cast<double>(n) / kFs + 0.7 * static_cast<double>(k));
    x[n] = static_cast<float>(v);
  }
  return x;
}

namespace {
// Delay (s) of mic m behind the array centre: far field when distance_m <= 0; else a source
// distance_m (horizontal) from the centre and height_m above it.
double delay_of(const ArrayGeometry& array, int m, double az_deg, double distance_m, double height_m) {
  if (distance_m <= 0) return array.arrival_time(m, az_deg);
  const double a = deg_to_rad(az_deg);
  const auto& q = array.mics[static_cast<size_t>(m)];
  const MicPosition c = array.centre();
  const double px = q.x - c.x, py = q.y - c.y, pz = q.z - c.z;
  const double sx = distance_m * std::cos(a), sy = distance_m * std::sin(a);
  const double direct = std::hypot(distance_m, height_m);
  return (std::sqrt((sx - px) * (sx - px) + (sy - py) * (sy - py) + (height_m - pz) * (height_m - pz)) - direct) /
         array.speed_of_sound;
}
void add_source(std::vector<std::vector<float>>& mix, const ArrayGeometry& array, const std::vector<float>& source,
                const std::function<double(double)>& azimuth_deg, double distance_m, double height_m, double gain);
}  // namespace

void add_far_field(std::vector<std::vector<float>>& mix, const ArrayGeometry& array, const std::vector<float>& source,
                   const std::function<double(double)>& azimuth_deg, double gain) {
  add_source(mix, array, source, azimuth_deg, 0.0, 0.0, gain);
}

void add_point_source(std::vector<std::vector<float>>& mix, const ArrayGeometry& array, const std::vector<float>& source,
                      const std::function<double(double)>& azimuth_deg, double distance_m, double gain, double height_m) {
  add_source(mix, array, source, azimuth_deg, distance_m, height_m, gain);
}

std::vector<std::vector<float>> point_source(const ArrayGeometry& array, const std::vector<float>& source, double azimuth_deg,
                                             double distance_m, double height_m) {
  std::vector<std::vector<float>> mix;
  add_point_source(mix, array, source, [azimuth_deg](double) { return azimuth_deg; }, distance_m, 1.0, height_m);
  return mix;
}

namespace {
void add_source(std::vector<std::vector<float>>& mix, const ArrayGeometry& array, const std::vector<float>& source,
                const std::function<double(double)>& azimuth_deg, double distance_m, double height_m, double gain) {
  if (mix.size() != static_cast<size_t>(array.mic_count())) mix.assign(static_cast<size_t>(array.mic_count()), {});
  const long n_src = static_cast<long>(source.size());
  double taps[2 * kHalfTaps];
  for (int m = 0; m < array.mic_count(); ++m) {
    auto& out = mix[static_cast<size_t>(m)];
    if (out.size() < source.size()) out.resize(source.size(), 0.0f);
    long i_shift = 0;  // pos = n - delay = n - i_shift + frac
    double frac = -1.0;
    for (long n = 0; n < n_src; ++n) {
      if (n % 256 == 0) {  // a moving source: refresh the delay (and the taps) every 256 samples
        const double delay = 64.0 + delay_of(array, m, azimuth_deg(static_cast<double>(n) / kFs), distance_m, height_m) * kFs;
        const long whole = static_cast<long>(std::ceil(delay));
        const double f = static_cast<double>(whole) - delay;  // in [0, 1)
        i_shift = whole;
        if (f != frac) {
          frac = f;
          for (int j = -kHalfTaps + 1; j <= kHalfTaps; ++j) {
            const double x = frac - j;
            const double sinc = std::abs(x) < 1e-12 ? 1.0 : std::sin(kPi * x) / (kPi * x);
            taps[j + kHalfTaps - 1] = sinc * (0.5 + 0.5 * std::cos(kPi * x / kHalfTaps));
          }
        }
      }
      const long i0 = n - i_shift;
      double acc = 0.0;
      for (int j = -kHalfTaps + 1; j <= kHalfTaps; ++j) {
        const long k = i0 + j;
        if (k < 0 || k >= n_src) continue;
        acc += source[static_cast<size_t>(k)] * taps[j + kHalfTaps - 1];
      }
      out[static_cast<size_t>(n)] += static_cast<float>(gain * acc);
    }
  }
}
}  // namespace

std::vector<std::vector<float>> far_field(const ArrayGeometry& array, const std::vector<float>& source, double azimuth_deg) {
  std::vector<std::vector<float>> mix;
  add_far_field(mix, array, source, [azimuth_deg](double) { return azimuth_deg; });
  return mix;
}

void add_sensor_noise(std::vector<std::vector<float>>& mix, double rms, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, static_cast<float>(rms));
  for (auto& ch : mix)
    for (float& v : ch) v += g(rng);
}

ArrayGeometry aira3() {
  ArrayGeometry a;
  a.name = "aira3";
  a.mics = {{0.0, 0.0, 0.0}, {0.0, -0.18, 0.0}, {-0.156, -0.09, 0.0}};
  a.speed_of_sound = 343.0;
  return a;
}

}  // namespace masa::test
