#include "masa/sim/image_source.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>

#include "masa/core/target_clones.hpp"

namespace masa::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Hann-windowed sinc taps for fractional delays f in [0, 1], tabulated at `steps` + 1 points
// and linearly interpolated: row i holds h_k = sinc(k - f) * hann((k - f) / (W + 1)) for
// k = -W .. W at f = i / steps.
class FractionalDelayTable {
 public:
  FractionalDelayTable(int half_width, int steps) : w_(half_width), steps_(steps), taps_(2 * half_width + 1) {
    table_.resize(static_cast<size_t>(steps_ + 1) * static_cast<size_t>(taps_));
    for (int i = 0; i <= steps_; ++i) {
      const double f = static_cast<double>(i) / steps_;
      for (int k = -w_; k <= w_; ++k) {
        const double x = k - f;
        const double sinc = std::abs(x) < 1e-12 ? 1.0 : std::sin(kPi * x) / (kPi * x);
        const double win = std::abs(x) >= w_ + 1 ? 0.0 : 0.5 * (1.0 + std::cos(kPi * x / (w_ + 1)));
        table_[static_cast<size_t>(i) * static_cast<size_t>(taps_) + static_cast<size_t>(k + w_)] =
            static_cast<float>(sinc * win);
      }
    }
  }
  int half_width() const { return w_; }
  int taps() const { return taps_; }
  int steps() const { return steps_; }
  const float* row(int i) const { return table_.data() + static_cast<size_t>(i) * static_cast<size_t>(taps_); }

 private:
  int w_, steps_, taps_;
  std::vector<float> table_;
};

const FractionalDelayTable& delay_table(int half_width) {
  // One table per filter width and thread (the library starts no threads; callers may).
  thread_local std::map<int, std::unique_ptr<FractionalDelayTable>> tables;
  auto& t = tables[half_width];
  if (!t) t = std::make_unique<FractionalDelayTable>(half_width, 1024);
  return *t;
}

// One image as heard at one mic.
struct Arrival {
  double delay;  // samples
  float amp;
  uint32_t mic;
};
constexpr size_t kBatch = 4096;

struct RenderTable {
  const float* rows;
  int taps, steps, half_width;
};

// Adds each arrival's fractional-delay pulse to its mic's response: the hot loop, built for
// AVX2 as well where the CPU has it (no FMA, so every build gives the same bits).
MASA_TARGET_CLONES("avx2", "default") void render_arrivals(const Arrival* a, size_t n, float* const* outs,
                                                                       size_t length, const RenderTable& t) {
  for (size_t i = 0; i < n; ++i) {
    const double n0f = std::floor(a[i].delay);
    const double frac = (a[i].delay - n0f) * t.steps;
    const int fi = std::min(static_cast<int>(frac), t.steps - 1);
    const float fw = static_cast<float>(frac - fi);
    const float* r0 = t.rows + static_cast<size_t>(fi) * static_cast<size_t>(t.taps);
    const float* r1 = r0 + t.taps;
    const long start = static_cast<long>(n0f) - t.half_width;
    float* out = outs[a[i].mic];
    const int k0 = start < 0 ? static_cast<int>(-start) : 0;
    const int k1 = std::min<long>(t.taps, static_cast<long>(length) - start);
    const float amp = a[i].amp;
    for (int k = k0; k < k1; ++k) out[start + k] += amp * (r0[k] + fw * (r1[k] - r0[k]));
  }
}

double coordinate(Vec3 p, int axis) { return axis == 0 ? p.x : (axis == 1 ? p.y : p.z); }

struct AxisImage {
  double pos = 0.0;   // image coordinate on this axis
  double gain = 1.0;  // product of the reflection coefficients met on this axis
  int order = 0;      // reflections on this axis
  double min_d2 = 0;  // smallest squared distance on this axis to any mic
};

std::vector<AxisImage> axis_images(double length, double s, double beta_lo, double beta_hi, int n,
                                   const std::vector<double>& mic_coords) {
  std::vector<AxisImage> out;
  for (int m = -n; m <= n; ++m) {
    for (int q = 0; q <= 1; ++q) {
      AxisImage a;
      a.pos = (1 - 2 * q) * s + 2.0 * m * length;
      const int lo = std::abs(m - q), hi = std::abs(m);
      a.order = lo + hi;
      a.gain = std::pow(beta_lo, lo) * std::pow(beta_hi, hi);
      a.min_d2 = INFINITY;
      for (double c : mic_coords) a.min_d2 = std::min(a.min_d2, (a.pos - c) * (a.pos - c));
      out.push_back(a);
    }
  }
  std::sort(out.begin(), out.end(), [](const AxisImage& x, const AxisImage& y) { return x.min_d2 < y.min_d2; });
  return out;
}

double max_direct_distance(std::span<const Vec3> sources, std::span<const Vec3> mics) {
  double d = 0.0;
  for (const Vec3& s : sources)
    for (const Vec3& m : mics) d = std::max(d, norm(s - m));
  return d;
}

double diagonal(const std::array<double, 3>& s) { return std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]); }

}  // namespace

size_t rir_length_samples(const ShoeboxRoom& room, std::span<const Vec3> sources, std::span<const Vec3> mics,
                          const ImageSourceOptions& o) {
  const double direct = max_direct_distance(sources, mics) / o.speed_of_sound;
  double length_s = o.length_s;
  if (length_s <= 0.0) {
    if (o.anechoic) {
      length_s = direct;
    } else {
      const double t = sabine_rt60(room, o.speed_of_sound);
      // With a maximum order, no image lies farther than this.
      const double order_bound =
          o.max_order >= 0
              ? (max_direct_distance(sources, mics) + 2.0 * (o.max_order + 1) * diagonal(room.size)) / o.speed_of_sound
              : INFINITY;
      if (std::isfinite(t) || std::isfinite(order_bound)) {
        // The specular decay of a shoebox outlasts Sabine's prediction (paths along the axes meet
        // fewer walls), so leave room for it.
        length_s = std::min(direct + 1.5 * t, order_bound);
      } else {
        throw SceneError(
            "no wall absorbs anything, so the reverberation never ends: give some absorption, or a "
            "max_order and a response length");
      }
    }
  }
  return static_cast<size_t>(std::ceil(length_s * o.sample_rate)) + static_cast<size_t>(o.sinc_half_width) + 2;
}

double estimated_image_count(const ShoeboxRoom& room, size_t length_samples, size_t mic_count,
                             const ImageSourceOptions& o) {
  const double r = static_cast<double>(length_samples) / o.sample_rate * o.speed_of_sound;
  double n = 4.0 / 3.0 * kPi * r * r * r / volume(room.size);
  if (o.anechoic) n = 1.0;
  if (o.max_order >= 0) {
    // Lattice points with |i| + |j| + |k| <= N, each holding one image.
    const double big_n = o.max_order;
    n = std::min(n, (2.0 * big_n * big_n * big_n + 6.0 * big_n * big_n + 7.0 * big_n + 3.0) * 4.0 / 3.0);
  }
  return std::max(1.0, n) * static_cast<double>(mic_count);
}

std::vector<std::vector<float>> image_source_rirs(const ShoeboxRoom& room, Vec3 source, std::span<const Vec3> mics,
                                                  const ImageSourceOptions& o) {
  if (auto err = validate(room)) throw SceneError(*err);
  if (o.sample_rate <= 0) throw SceneError("sample rate must be positive");
  if (!(o.speed_of_sound > 0)) throw SceneError("speed of sound must be positive");
  if (o.sinc_half_width < 1 || o.sinc_half_width > 512) throw SceneError("sinc_half_width must be in [1, 512]");
  if (!inside(room.size, source)) throw SceneError("source " + to_string(source) + " is outside the room");
  for (const Vec3& m : mics) {
    if (!inside(room.size, m)) throw SceneError("mic " + to_string(m) + " is outside the room");
    if (norm(m - source) < 1e-3) throw SceneError("source " + to_string(source) + " coincides with a mic");
  }
  const Vec3 src_span[1] = {source};
  const size_t length = rir_length_samples(room, src_span, mics, o);
  const double images = estimated_image_count(room, length, mics.size(), o);
  if (images > o.max_images) {
    char b[256];
    std::snprintf(b, sizeof b,
                  "the response (%.2f s) would need about %.3g image sources (more than %.3g): lower the RT60, or set "
                  "max_order",
                  static_cast<double>(length) / o.sample_rate, images, o.max_images);
    throw SceneError(b);
  }

  const FractionalDelayTable& table = delay_table(o.sinc_half_width);
  const int w = table.half_width();
  const double fs = o.sample_rate, c = o.speed_of_sound;
  const double max_delay = static_cast<double>(length) - w - 2;  // latest arrival kept, in samples
  const double max_dist = max_delay / fs * c;

  std::array<double, kWalls> beta{};
  for (int i = 0; i < kWalls; ++i)
    beta[static_cast<size_t>(i)] = std::sqrt(1.0 - room.absorption[static_cast<size_t>(i)]);
  std::array<std::vector<AxisImage>, 3> axes;
  for (int a = 0; a < 3; ++a) {
    std::vector<double> mc;
    for (const Vec3& m : mics) mc.push_back(coordinate(m, a));
    const double len = room.size[static_cast<size_t>(a)];
    int n = o.anechoic ? 0 : static_cast<int>(std::ceil(max_dist / (2.0 * len))) + 1;
    if (o.max_order >= 0) n = std::min(n, o.max_order / 2 + 1);  // |m| reflections need order >= 2|m| - 1
    axes[static_cast<size_t>(a)] = axis_images(len, coordinate(source, a), beta[static_cast<size_t>(2 * a)],
                                               beta[static_cast<size_t>(2 * a + 1)], n, mc);
    if (o.anechoic) {  // direct path only
      auto& v = axes[static_cast<size_t>(a)];
      v.erase(std::remove_if(v.begin(), v.end(), [](const AxisImage& x) { return x.order != 0; }), v.end());
    }
  }
  const int max_order = o.anechoic ? 0 : (o.max_order < 0 ? INT32_MAX : o.max_order);

  const size_t nm = mics.size();
  std::vector<std::vector<float>> rirs(nm, std::vector<float>(length, 0.0f));
  std::vector<float*> outs(nm);
  for (size_t m = 0; m < nm; ++m) outs[m] = rirs[m].data();
  std::vector<double> mx(nm), my(nm), mz(nm);
  for (size_t m = 0; m < nm; ++m) {
    mx[m] = mics[m].x;
    my[m] = mics[m].y;
    mz[m] = mics[m].z;
  }
  // Optional split into the part before and after split_distance (complementary raised-cosine
  // weights over split_ramp metres, so early + late = all for every image).
  const bool split = o.part != ImagePart::all && o.split_distance > 0.0;
  const double ramp = std::max(1e-6, o.split_ramp);
  const double lo = o.split_distance - 0.5 * ramp, hi = o.split_distance + 0.5 * ramp;
  const double keep_max = split && o.part == ImagePart::early ? std::min(max_dist, hi) : max_dist;
  const double keep_max2 = keep_max * keep_max;
  const double keep_min2 = split && o.part == ImagePart::late ? lo * lo : -1.0;
  auto weight = [&](double d) {
    if (!split) return 1.0;
    double late = d <= lo ? 0.0 : (d >= hi ? 1.0 : 0.5 - 0.5 * std::cos(kPi * (d - lo) / ramp));
    return o.part == ImagePart::late ? late : 1.0 - late;
  };

  std::vector<Arrival> batch;
  batch.reserve(kBatch);
  const RenderTable rt{table.row(0), table.taps(), table.steps(), w};
  for (const AxisImage& ix : axes[0]) {
    if (ix.min_d2 > keep_max2) break;  // sorted by min_d2
    if (ix.order > max_order || ix.gain == 0.0) continue;
    for (const AxisImage& iy : axes[1]) {
      if (ix.min_d2 + iy.min_d2 > keep_max2) break;
      const int oxy = ix.order + iy.order;
      if (oxy > max_order || iy.gain == 0.0) continue;
      const double gxy = ix.gain * iy.gain;
      for (const AxisImage& iz : axes[2]) {
        if (ix.min_d2 + iy.min_d2 + iz.min_d2 > keep_max2) break;
        if (oxy + iz.order > max_order || iz.gain == 0.0) continue;
        const double g = gxy * iz.gain;
        for (size_t m = 0; m < nm; ++m) {
          const double dx = ix.pos - mx[m], dy = iy.pos - my[m], dz = iz.pos - mz[m];
          const double d2 = dx * dx + dy * dy + dz * dz;
          if (d2 > keep_max2 || d2 < keep_min2) continue;
          const double d = std::sqrt(d2);
          const double amp = g / d * weight(d);
          if (amp == 0.0) continue;
          batch.push_back({d / c * fs, static_cast<float>(amp), static_cast<uint32_t>(m)});
          if (batch.size() == kBatch) {
            render_arrivals(batch.data(), batch.size(), outs.data(), length, rt);
            batch.clear();
          }
        }
      }
    }
  }
  render_arrivals(batch.data(), batch.size(), outs.data(), length, rt);
  return rirs;
}

}  // namespace masa::sim
