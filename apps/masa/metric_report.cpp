#include "metric_report.hpp"

#include <cmath>
#include <cstdio>

#include "masa/metrics/bss_eval.hpp"
#include "masa/metrics/si_sdr.hpp"
#include "masa/metrics/stoi.hpp"

namespace masa::cli {

MetricValues compute_metrics(const std::vector<float>& ref, const std::vector<float>& deg, int rate, bool with_pesq) {
  MetricValues v;
  v.sample_rate = rate;
  v.samples = ref.size();
  const auto s = metrics::stoi_detail(ref, deg, rate, false);
  v.stoi = s.value;
  v.stoi_too_short = s.too_short;
  v.estoi = metrics::stoi_detail(ref, deg, rate, true).value;
  v.sdr_db = metrics::bss_eval_sdr(ref, deg, 512).sdr_db;
  v.si_sdr_db = metrics::si_sdr(ref, deg);
  if (with_pesq) {
    v.pesq = pesq_external(ref, deg, rate);
  } else {
    v.pesq.reason = "not requested";
  }
  return v;
}

nlohmann::json metrics_json(const MetricValues& v) {
  nlohmann::json j;
  nlohmann::json non_finite = nlohmann::json::object();
  auto num = [&](const char* key, double x) {
    if (std::isfinite(x)) {
      j[key] = x;
    } else {
      j[key] = nullptr;
      non_finite[key] = std::isnan(x) ? "nan" : (x > 0 ? "inf" : "-inf");
    }
  };
  num("stoi", v.stoi);
  num("estoi", v.estoi);
  num("sdr_db", v.sdr_db);
  num("si_sdr_db", v.si_sdr_db);
  if (v.stoi_too_short) j["stoi_note"] = "fewer than 30 frames after silence removal: 1e-5, as pystoi returns";
  if (v.pesq.available) {
    j["pesq"] = {{"available", true}, {"mos_lqo", v.pesq.mos_lqo}, {"mode", v.pesq.mode}, {"backend", v.pesq.backend}};
  } else {
    j["pesq"] = {{"available", false}, {"reason", v.pesq.reason}};
  }
  if (!non_finite.empty()) j["non_finite"] = non_finite;
  return j;
}

std::string format_value(double v, int decimals) {
  if (std::isnan(v)) return "n/a";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

}  // namespace masa::cli
