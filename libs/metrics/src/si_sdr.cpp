#include "masa/metrics/si_sdr.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace masa::metrics {

namespace {

template <class T>
double compute(std::span<const T> s, std::span<const T> y) {
  if (s.size() != y.size())
    throw MetricError("SI-SDR: the signals differ in length (" + std::to_string(s.size()) + " and " + std::to_string(y.size()) +
                      " samples)");
  if (s.empty()) throw MetricError("SI-SDR: the signals are empty");
  double ms = 0.0, my = 0.0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (!std::isfinite(static_cast<double>(s[i])) || !std::isfinite(static_cast<double>(y[i])))
      throw MetricError("SI-SDR: sample " + std::to_string(i) + " is not finite");
    ms += static_cast<double>(s[i]);
    my += static_cast<double>(y[i]);
  }
  ms /= static_cast<double>(s.size());
  my /= static_cast<double>(s.size());
  double ss = 0.0, sy = 0.0, yy = 0.0;
  for (size_t i = 0; i < s.size(); ++i) {
    const double a = static_cast<double>(s[i]) - ms, b = static_cast<double>(y[i]) - my;
    ss += a * a;
    sy += a * b;
    yy += b * b;
  }
  if (ss == 0.0) throw MetricError("SI-SDR: the reference is constant (zero after mean removal)");
  // A constant estimate has neither target nor error left after mean removal: 0/0, not the +inf
  // that the error term alone would give.
  if (yy == 0.0) throw MetricError("SI-SDR: the estimate is constant (zero after mean removal); SI-SDR is undefined");
  const double alpha = sy / ss;
  double target = 0.0, noise = 0.0;
  for (size_t i = 0; i < s.size(); ++i) {
    const double t = alpha * (static_cast<double>(s[i]) - ms);
    const double e = (static_cast<double>(y[i]) - my) - t;
    target += t * t;
    noise += e * e;
  }
  if (noise == 0.0) return std::numeric_limits<double>::infinity();
  if (target == 0.0) return -std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(target / noise);
}

}  // namespace

double si_sdr(std::span<const float> reference, std::span<const float> estimate) { return compute(reference, estimate); }
double si_sdr(std::span<const double> reference, std::span<const double> estimate) { return compute(reference, estimate); }

}  // namespace masa::metrics
