#pragma once
// Shoebox rooms: geometry, per-wall absorption and the classical reverberation formulas.
//
// Room coordinates: metres, one corner at the origin, walls on the planes x = 0, x = Lx,
// y = 0, y = Ly, z = 0 (floor), z = Lz (ceiling). Every per-wall array uses that order.
#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

namespace masa::sim {

// Every error the simulator reports (bad geometry, unreachable RT60, bad signals). The text
// names the field or source and says what was expected.
struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;
};
inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline double norm(Vec3 a) { return std::sqrt(dot(a, a)); }
std::string to_string(Vec3 p);

inline constexpr int kWalls = 6;
using WallArray = std::array<double, kWalls>;
// Names of the walls in WallArray order: "x0", "x1", "y0", "y1", "floor", "ceiling".
const std::array<const char*, kWalls>& wall_names();

struct ShoeboxRoom {
  std::array<double, 3> size{};  // Lx, Ly, Lz (m)
  WallArray absorption{};        // energy absorption coefficient of each wall, in [0, 1]
};

double volume(const std::array<double, 3>& size);
double surface(const std::array<double, 3>& size);
WallArray wall_areas(const std::array<double, 3>& size);
// Area-weighted mean absorption.
double mean_absorption(const ShoeboxRoom& room);

// Sabine: T = 24 ln(10) V / (c S ᾱ). Infinite when nothing absorbs.
double sabine_rt60(const ShoeboxRoom& room, double speed_of_sound);
// Eyring: T = 24 ln(10) V / (-c S ln(1 - ᾱ)). Zero when ᾱ = 1.
double eyring_rt60(const ShoeboxRoom& room, double speed_of_sound);
// Sabine inversion: the uniform absorption that gives rt60 (greater than 1 when the room
// cannot be that dry).
double sabine_absorption(const std::array<double, 3>& size, double rt60, double speed_of_sound);

// True when p lies inside the room at least `margin` metres from every wall.
bool inside(const std::array<double, 3>& size, Vec3 p, double margin = 0.0);

// Checks sizes (finite, > 0) and absorption (finite, in [0, 1]). Returns an error text.
std::optional<std::string> validate(const ShoeboxRoom& room);

}  // namespace masa::sim
