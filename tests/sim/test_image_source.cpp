// Image-source responses: direct path delay and 1/r level, causality, energy decay,
// reflection geometry, max order and anechoic mode.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "masa/sim/image_source.hpp"
#include "sim_test_support.hpp"

namespace masa::sim {
namespace {

constexpr int kFs = 48000;

// Centre of energy of the samples around index i (sub-sample peak position of a sinc pulse).
double peak_position(const std::vector<float>& h, size_t around, int half = 3) {
  double num = 0.0, den = 0.0;
  for (long i = static_cast<long>(around) - half; i <= static_cast<long>(around) + half; ++i) {
    num += i * static_cast<double>(h[static_cast<size_t>(i)]);
    den += h[static_cast<size_t>(i)];
  }
  return num / den;
}

size_t argmax_abs(const std::vector<float>& h) {
  size_t a = 0;
  for (size_t i = 0; i < h.size(); ++i)
    if (std::abs(h[i]) > std::abs(h[a])) a = i;
  return a;
}

TEST(ImageSource, AnechoicDirectPathHasExactDelayAndOneOverRLevel) {
  ShoeboxRoom room{{8.0, 6.0, 3.0}, {}};
  room.absorption.fill(0.3);
  ImageSourceOptions o;
  o.anechoic = true;
  const Vec3 src{5.0, 3.3, 1.7};
  const std::vector<Vec3> mics{{2.0, 2.0, 1.2}, {2.0, 1.82, 1.2}, {1.844, 1.91, 1.2}};
  const auto h = image_source_rirs(room, src, mics, o);
  ASSERT_EQ(h.size(), 3u);
  for (size_t m = 0; m < mics.size(); ++m) {
    const double d = norm(src - mics[m]);
    const double tau = d / 343.0 * kFs;
    // The band-limited pulse sums to its gain; its centre of mass sits at the delay.
    const double area = std::accumulate(h[m].begin(), h[m].end(), 0.0);
    EXPECT_NEAR(area, 1.0 / d, 0.01 / d) << "mic " << m;
    const size_t pk = argmax_abs(h[m]);
    EXPECT_NEAR(static_cast<double>(pk), tau, 0.51);
    double num = 0.0;
    for (size_t i = 0; i < h[m].size(); ++i) num += static_cast<double>(i) * h[m][i];
    EXPECT_NEAR(num / area, tau, 0.02) << "mic " << m;
  }
}

TEST(ImageSource, CausalAndDecaying) {
  ShoeboxRoom room{{6.0, 5.0, 3.0}, {}};
  room.absorption.fill(0.35);
  ImageSourceOptions o;
  const Vec3 src{4.1, 3.2, 1.5}, mic{2.2, 1.8, 1.2};
  const Vec3 mics[1] = {mic};
  const auto h = image_source_rirs(room, src, mics, o)[0];
  const double tau = norm(src - mic) / 343.0 * kFs;
  // Nothing before the direct sound (less the fractional-delay filter's half width).
  const size_t first = static_cast<size_t>(std::floor(tau)) - static_cast<size_t>(o.sinc_half_width);
  for (size_t i = 0; i < first; ++i) ASSERT_EQ(h[i], 0.0f) << "sample " << i;
  // The direct sound is the strongest arrival.
  EXPECT_NEAR(static_cast<double>(argmax_abs(h)), tau, 1.0);
  // Energy in successive 50 ms windows after the direct sound only falls.
  const size_t w = kFs / 20;
  double prev = INFINITY;
  for (size_t a = static_cast<size_t>(tau) + 200; a + w <= h.size(); a += w) {
    double e = 0.0;
    for (size_t i = a; i < a + w; ++i) e += static_cast<double>(h[i]) * h[i];
    EXPECT_LT(e, prev) << "window at " << a;
    prev = e;
  }
}

TEST(ImageSource, FirstOrderReflectionsAtTheirImagePositions) {
  ShoeboxRoom room{{7.0, 5.0, 3.2}, {}};
  room.absorption.fill(0.19);  // beta = 0.9
  ImageSourceOptions o;
  o.max_order = 1;
  const Vec3 src{4.0, 2.0, 1.0}, mic{2.5, 3.0, 1.5};
  const Vec3 mics[1] = {mic};
  const auto h = image_source_rirs(room, src, mics, o)[0];
  // The floor image sits at z = -1.0: a pulse of amplitude beta / r there.
  const Vec3 floor_image{4.0, 2.0, -1.0};
  const double r = norm(floor_image - mic);
  const double tau = r / 343.0 * kFs;
  double area = 0.0;
  for (long i = static_cast<long>(tau) - 20; i <= static_cast<long>(tau) + 21; ++i) area += h[static_cast<size_t>(i)];
  EXPECT_NEAR(area, 0.9 / r, 0.02 / r);
  EXPECT_NEAR(peak_position(h, argmax_abs(std::vector<float>(h.begin() + static_cast<long>(tau) - 3,
                                                             h.begin() + static_cast<long>(tau) + 4)) +
                                   static_cast<size_t>(tau) - 3),
              tau, 0.3);
}

TEST(ImageSource, MaxOrderZeroIsTheDirectPathOnly) {
  ShoeboxRoom room{{6.0, 5.0, 3.0}, {}};
  room.absorption.fill(0.2);
  ImageSourceOptions a, b;
  a.max_order = 0;
  b.anechoic = true;
  const Vec3 src{4.0, 3.0, 1.5};
  const Vec3 mics[1] = {{2.0, 2.0, 1.2}};
  const auto ha = image_source_rirs(room, src, mics, a)[0];
  const auto hb = image_source_rirs(room, src, mics, b)[0];
  const size_t n = std::min(ha.size(), hb.size());
  for (size_t i = 0; i < n; ++i) ASSERT_FLOAT_EQ(ha[i], hb[i]);
  for (size_t i = n; i < ha.size(); ++i) ASSERT_EQ(ha[i], 0.0f);
}

TEST(ImageSource, ReciprocalSourceAndMic) {
  ShoeboxRoom room{{5.0, 4.0, 2.7}, {0.2, 0.3, 0.25, 0.4, 0.1, 0.5}};
  ImageSourceOptions o;
  o.length_s = 0.15;
  const Vec3 p{3.7, 1.1, 1.6}, q{1.2, 2.9, 1.1};
  const Vec3 mq[1] = {q}, mp[1] = {p};
  const auto h1 = image_source_rirs(room, p, mq, o)[0];
  const auto h2 = image_source_rirs(room, q, mp, o)[0];
  ASSERT_EQ(h1.size(), h2.size());
  double err = 0.0, e = 0.0;
  for (size_t i = 0; i < h1.size(); ++i) {
    err += (h1[i] - h2[i]) * (h1[i] - h2[i]);
    e += h1[i] * h1[i];
  }
  EXPECT_LT(err / e, 1e-9);
}

TEST(ImageSource, RefusesPositionsOutsideTheRoom) {
  ShoeboxRoom room{{4.0, 4.0, 3.0}, {}};
  room.absorption.fill(0.3);
  const Vec3 mics[1] = {{2.0, 2.0, 1.0}};
  EXPECT_THROW(image_source_rirs(room, {4.5, 2.0, 1.0}, mics, {}), SceneError);
  const Vec3 bad_mics[1] = {{2.0, -0.1, 1.0}};
  EXPECT_THROW(image_source_rirs(room, {1.0, 1.0, 1.0}, bad_mics, {}), SceneError);
}

TEST(ImageSource, CostGuardNamesTheImageCount) {
  ShoeboxRoom room{{4.0, 4.0, 3.0}, {}};
  room.absorption.fill(0.001);
  const Vec3 mics[1] = {{2.0, 2.0, 1.0}};
  try {
    image_source_rirs(room, {1.0, 1.0, 1.0}, mics, {});
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_THAT_TEXT(e.what(), "image sources");
  }
}

}  // namespace
}  // namespace masa::sim

namespace masa::sim {
namespace {

// Allen & Berkley's sum written out directly: every lattice image (n, l, m) and mirror
// (u, v, w), its reflection count per wall, and its pulse computed in double precision.
std::vector<double> brute_force_rir(const ShoeboxRoom& room, Vec3 s, Vec3 r, int max_order, size_t length, int w) {
  constexpr double kPi = 3.14159265358979323846;
  std::vector<double> h(length, 0.0);
  const double lx = room.size[0], ly = room.size[1], lz = room.size[2];
  double b[6];
  for (int i = 0; i < 6; ++i) b[i] = std::sqrt(1.0 - room.absorption[static_cast<size_t>(i)]);
  const int n = max_order;
  for (int nx = -n; nx <= n; ++nx)
    for (int ny = -n; ny <= n; ++ny)
      for (int nz = -n; nz <= n; ++nz)
        for (int u = 0; u <= 1; ++u)
          for (int v = 0; v <= 1; ++v)
            for (int q = 0; q <= 1; ++q) {
              const int order =
                  std::abs(nx - u) + std::abs(nx) + std::abs(ny - v) + std::abs(ny) + std::abs(nz - q) + std::abs(nz);
              if (order > max_order) continue;
              const Vec3 img{(1 - 2 * u) * s.x + 2 * nx * lx, (1 - 2 * v) * s.y + 2 * ny * ly,
                             (1 - 2 * q) * s.z + 2 * nz * lz};
              const double g = std::pow(b[0], std::abs(nx - u)) * std::pow(b[1], std::abs(nx)) *
                               std::pow(b[2], std::abs(ny - v)) * std::pow(b[3], std::abs(ny)) *
                               std::pow(b[4], std::abs(nz - q)) * std::pow(b[5], std::abs(nz));
              const double d = norm(img - r);
              const double tau = d / 343.0 * 48000.0;
              for (long k = static_cast<long>(std::floor(tau)) - w; k <= static_cast<long>(std::floor(tau)) + w; ++k) {
                if (k < 0 || k >= static_cast<long>(length)) continue;
                const double x = static_cast<double>(k) - tau;
                const double sinc = std::abs(x) < 1e-12 ? 1.0 : std::sin(kPi * x) / (kPi * x);
                const double win = std::abs(x) >= w + 1 ? 0.0 : 0.5 * (1.0 + std::cos(kPi * x / (w + 1)));
                h[static_cast<size_t>(k)] += g / d * sinc * win;
              }
            }
  return h;
}

TEST(ImageSource, MatchesAllenBerkleyWrittenOut) {
  const ShoeboxRoom room{{4.3, 3.1, 2.6}, {0.1, 0.35, 0.2, 0.6, 0.05, 0.45}};
  const Vec3 s{3.1, 0.9, 1.7}, r{1.2, 2.2, 1.1};
  ImageSourceOptions o;
  o.max_order = 6;
  const Vec3 mics[1] = {r};
  const auto h = image_source_rirs(room, s, mics, o)[0];
  const auto ref = brute_force_rir(room, s, r, 6, h.size(), o.sinc_half_width);
  double err = 0.0, e = 0.0;
  for (size_t i = 0; i < h.size(); ++i) {
    err += (h[i] - ref[i]) * (h[i] - ref[i]);
    e += ref[i] * ref[i];
  }
  std::printf("written-out Allen & Berkley vs ours: error %.1f dB, %zu samples\n", 10.0 * std::log10(err / e),
              h.size());
  EXPECT_LT(10.0 * std::log10(err / e), -80.0);
}

TEST(ImageSource, EachWallAbsorbsOnlyItsOwnReflections) {
  // Make one wall fully absorbing: its first-order image disappears, the others stay.
  const Vec3 s{3.0, 1.0, 1.0}, r{1.5, 2.0, 1.6};
  const std::array<double, 3> size{5.0, 4.0, 3.0};
  const std::array<Vec3, 6> first{Vec3{-s.x, s.y, s.z}, Vec3{2 * size[0] - s.x, s.y, s.z},
                                  Vec3{s.x, -s.y, s.z}, Vec3{s.x, 2 * size[1] - s.y, s.z},
                                  Vec3{s.x, s.y, -s.z}, Vec3{s.x, s.y, 2 * size[2] - s.z}};
  ImageSourceOptions o;
  o.max_order = 1;
  const Vec3 mics[1] = {r};
  for (int wall = 0; wall < 6; ++wall) {
    ShoeboxRoom room{size, {}};
    room.absorption.fill(0.0);
    room.absorption[static_cast<size_t>(wall)] = 1.0;
    const auto h = image_source_rirs(room, s, mics, o)[0];
    for (int k = 0; k < 6; ++k) {
      const double d = norm(first[static_cast<size_t>(k)] - r);
      const size_t at = static_cast<size_t>(std::lround(d / 343.0 * 48000.0));
      double peak = 0.0;
      for (size_t i = at - 1; i <= at + 1; ++i) peak = std::max(peak, static_cast<double>(std::abs(h[i])));
      if (k == wall) {
        EXPECT_LT(peak, 0.1 / d) << "wall " << wall_names()[static_cast<size_t>(wall)] << " should absorb its image";
      } else {
        EXPECT_GT(peak, 0.5 / d) << "wall " << wall_names()[static_cast<size_t>(k)] << " image missing";
      }
    }
  }
}

}  // namespace
}  // namespace masa::sim
