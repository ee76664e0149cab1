#include "masa/evaluation/metric_report.hpp"

#include <cmath>
#include <cstdio>

#include <cstdlib>
#include <string>

#include "masa/metrics/bss_eval.hpp"
#include "masa/metrics/pesq.hpp"
#include "masa/metrics/si_sdr.hpp"
#include "masa/metrics/stoi.hpp"

namespace masa::evaluation {

namespace {

// The table's PESQ and the narrowband scores beside it.
void compute_pesq(const std::vector<float>& ref_in, const std::vector<float>& deg_in, int rate, MetricValues& v) {
  std::vector<float> ref = ref_in, deg = deg_in;
  const int r = to_pesq_rate(ref, deg, rate);
  try {
    const auto nb = metrics::pesq(ref, deg, r, metrics::PesqMode::narrowband);
    v.pesq_nb = nb.mos_lqo;
    v.pesq_nb_raw = nb.raw;
    v.pesq.available = true;
    v.pesq.backend = "masa (libs/metrics)";
    if (r == 16000) {
      v.pesq.mos_lqo = metrics::pesq(ref, deg, r, metrics::PesqMode::wideband).mos_lqo;
      v.pesq.mode = "wb";
    } else {
      v.pesq.mos_lqo = nb.mos_lqo;
      v.pesq.mode = "nb";
    }
  } catch (const metrics::MetricError& e) {
    v.pesq = {};
    v.pesq.reason = e.what();
  }
}

}  // namespace

MetricValues intelligibility_metrics(const std::vector<float>& ref, const std::vector<float>& deg, int rate) {
  MetricValues v;
  v.sample_rate = rate;
  v.samples = ref.size();
  const auto s = metrics::stoi_detail(ref, deg, rate, false);
  v.stoi = s.value;
  v.stoi_too_short = s.too_short;
  v.estoi = metrics::stoi_detail(ref, deg, rate, true).value;
  return v;
}

MetricValues compute_metrics(const std::vector<float>& ref, const std::vector<float>& deg, int rate, bool with_pesq) {
  MetricValues v = intelligibility_metrics(ref, deg, rate);
  v.sdr_db = metrics::bss_eval_sdr(ref, deg, 512).sdr_db;
  v.si_sdr_db = metrics::si_sdr(ref, deg);
  const char* sel = std::getenv("MASA_PESQ");
  if (!with_pesq) {
    v.pesq.reason = "not requested";
  } else if (sel != nullptr && std::string(sel) == "off") {
    v.pesq.reason = "disabled (MASA_PESQ=off)";
  } else {
    compute_pesq(ref, deg, rate, v);
  }
  if (with_pesq) {
    if (const char* x = std::getenv("MASA_PESQ_CROSS_CHECK"); x != nullptr && *x != '\0' && std::string(x) != "off")
      v.pesq_cross_check = pesq_external(ref, deg, rate, x);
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
  auto pesq_json = [](const PesqOutcome& p) {
    if (p.available) return nlohmann::json{{"available", true}, {"mos_lqo", p.mos_lqo}, {"mode", p.mode}, {"backend", p.backend}};
    return nlohmann::json{{"available", false}, {"reason", p.reason}};
  };
  j["pesq"] = pesq_json(v.pesq);
  if (v.pesq.available) {
    j["pesq"]["nb_mos_lqo"] = v.pesq_nb;
    j["pesq"]["nb_raw"] = v.pesq_nb_raw;
  }
  if (v.pesq_cross_check) j["pesq_cross_check"] = pesq_json(*v.pesq_cross_check);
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

}  // namespace masa::evaluation
