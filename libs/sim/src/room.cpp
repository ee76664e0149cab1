#include "masa/sim/room.hpp"

#include <cstdio>

namespace masa::sim {

std::string to_string(Vec3 p) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.3f, %.3f, %.3f)", p.x, p.y, p.z);
  return b;
}

const std::array<const char*, kWalls>& wall_names() {
  static const std::array<const char*, kWalls> names{"x0", "x1", "y0", "y1", "floor", "ceiling"};
  return names;
}

double volume(const std::array<double, 3>& s) { return s[0] * s[1] * s[2]; }
double surface(const std::array<double, 3>& s) { return 2.0 * (s[0] * s[1] + s[0] * s[2] + s[1] * s[2]); }

WallArray wall_areas(const std::array<double, 3>& s) {
  const double yz = s[1] * s[2], xz = s[0] * s[2], xy = s[0] * s[1];
  return {yz, yz, xz, xz, xy, xy};
}

double mean_absorption(const ShoeboxRoom& room) {
  const WallArray a = wall_areas(room.size);
  double sum = 0.0, area = 0.0;
  for (int w = 0; w < kWalls; ++w) {
    sum += a[static_cast<size_t>(w)] * room.absorption[static_cast<size_t>(w)];
    area += a[static_cast<size_t>(w)];
  }
  return area > 0 ? sum / area : 0.0;
}

namespace {
double sabine_constant(double c) { return 24.0 * std::log(10.0) / c; }  // 0.161 s/m at 343 m/s
}  // namespace

double sabine_rt60(const ShoeboxRoom& room, double c) {
  const double a = mean_absorption(room);
  if (a <= 0.0) return INFINITY;
  return sabine_constant(c) * volume(room.size) / (surface(room.size) * a);
}

double eyring_rt60(const ShoeboxRoom& room, double c) {
  const double a = mean_absorption(room);
  if (a <= 0.0) return INFINITY;
  if (a >= 1.0) return 0.0;
  return sabine_constant(c) * volume(room.size) / (-surface(room.size) * std::log(1.0 - a));
}

double sabine_absorption(const std::array<double, 3>& size, double rt60, double c) {
  return sabine_constant(c) * volume(size) / (surface(size) * rt60);
}

bool inside(const std::array<double, 3>& s, Vec3 p, double margin) {
  return p.x >= margin && p.x <= s[0] - margin && p.y >= margin && p.y <= s[1] - margin && p.z >= margin &&
         p.z <= s[2] - margin;
}

std::optional<std::string> validate(const ShoeboxRoom& room) {
  for (int i = 0; i < 3; ++i) {
    const double v = room.size[static_cast<size_t>(i)];
    if (!std::isfinite(v) || v <= 0.0) {
      return "room size must be three positive lengths in metres, got " + std::to_string(v) + " for " + "xyz"[i];
    }
  }
  for (int w = 0; w < kWalls; ++w) {
    const double a = room.absorption[static_cast<size_t>(w)];
    if (!std::isfinite(a) || a < 0.0 || a > 1.0) {
      return std::string("absorption of wall ") + wall_names()[static_cast<size_t>(w)] + " must be in [0, 1], got " +
             std::to_string(a);
    }
  }
  return std::nullopt;
}

}  // namespace masa::sim
