#pragma once
// Every metric of one reference/degraded pair, as `masa metrics` and `masa eval` report them.
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "masa/evaluation/pesq_backend.hpp"

namespace masa::evaluation {

struct MetricValues {
  int sample_rate = 0;
  size_t samples = 0;
  double stoi = 0, estoi = 0;
  bool stoi_too_short = false;
  double sdr_db = 0, si_sdr_db = 0;  // may be ±inf
  // In-house PESQ (libs/metrics): the table's value — P.862.2 wideband MOS-LQO at 16 kHz (other
  // rates above 8 kHz resampled to 16 kHz), P.862.1 narrowband MOS-LQO at 8 kHz.
  PesqOutcome pesq;
  double pesq_nb = NAN, pesq_nb_raw = NAN;  // P.862 narrowband beside it (MOS-LQO, raw)
  // An external backend's value beside ours, only when MASA_PESQ_CROSS_CHECK names one
  // (python, command or auto): a cross-check, off by default.
  std::optional<PesqOutcome> pesq_cross_check;
};

// ref and deg: mono, same length, same rate. Throws metrics::MetricError on degenerate input
// (PESQ's own refusals — too short, no speech — are reported as PESQ unavailable with the reason).
// MASA_PESQ=off skips PESQ.
MetricValues compute_metrics(const std::vector<float>& ref, const std::vector<float>& deg, int rate, bool with_pesq);
// STOI and ESTOI only (what a silent degraded signal still has; the rest left at their defaults).
MetricValues intelligibility_metrics(const std::vector<float>& ref, const std::vector<float>& deg, int rate);

// JSON numbers (infinities as null, which JSON lacks, with a note in "non_finite").
nlohmann::json metrics_json(const MetricValues& v);

// "12.34" / "inf" / "-inf" with `decimals` digits.
std::string format_value(double v, int decimals);

}  // namespace masa::evaluation
