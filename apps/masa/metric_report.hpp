#pragma once
// Every metric of one reference/degraded pair, as `masa metrics` and `masa eval` report them.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pesq_backend.hpp"

namespace masa::cli {

struct MetricValues {
  int sample_rate = 0;
  size_t samples = 0;
  double stoi = 0, estoi = 0;
  bool stoi_too_short = false;
  double sdr_db = 0, si_sdr_db = 0;  // may be ±inf
  PesqOutcome pesq;
};

// ref and deg: mono, same length, same rate. Throws metrics::MetricError on degenerate input.
MetricValues compute_metrics(const std::vector<float>& ref, const std::vector<float>& deg, int rate, bool with_pesq);

// JSON numbers (infinities as null, which JSON lacks, with a note in "non_finite").
nlohmann::json metrics_json(const MetricValues& v);

// "12.34" / "inf" / "-inf" with `decimals` digits.
std::string format_value(double v, int decimals);

}  // namespace masa::cli
