#include "masa/evaluation/segmented_scoring.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "masa/audio_io/wav_file.hpp"
#include "masa/metrics/alignment.hpp"
#include "masa/runtime/agent.hpp"

namespace masa::evaluation {

namespace fs = std::filesystem;

namespace {

rt::OfflineInput open_mono(const fs::path& path, int rate, const std::string& role) {
  const auto info = audio_io::read_audio_info(path);
  if (info.channels != 1)
    throw rt::ConfigError(path.string() + ": has " + std::to_string(info.channels) + " channels; the " + role + " must be mono");
  return rt::OfflineInput(path, rt::OfflineInput::Options{.output_rate = rate, .role = role});
}

bool all_zero(const std::vector<float>& x) {
  return std::all_of(x.begin(), x.end(), [](float v) { return v == 0.0f; });
}

std::string seconds(double t) { return format_value(t, 3); }

// What a silent degraded signal still has: STOI and ESTOI; SDR is undefined (mir_eval refuses
// it too).
MetricValues silent_degraded_metrics(const std::vector<float>& ref, const std::vector<float>& deg, int rate, const std::string& role) {
  MetricValues v = intelligibility_metrics(ref, deg, rate);
  v.sdr_db = v.si_sdr_db = -std::numeric_limits<double>::infinity();
  v.pesq.reason = "the " + role + " is silent";
  return v;
}

// Length-weighted means over the scored segments; one segment's values as they are.
MetricValues mean_of(const std::vector<ScoringSegment>& segments) {
  std::vector<const ScoringSegment*> scored;
  for (const auto& s : segments)
    if (s.scored) scored.push_back(&s);
  if (scored.size() == 1) return scored.front()->values;
  MetricValues m;
  if (scored.empty()) return m;
  m.sample_rate = scored.front()->values.sample_rate;
  double pesq_weight = 0;
  bool cross_all = true;
  double cross_weight = 0, cross_sum = 0;
  for (const auto* s : scored) {
    const auto& v = s->values;
    const double w = static_cast<double>(v.samples);
    m.samples += v.samples;
    m.stoi += w * v.stoi;
    m.estoi += w * v.estoi;
    m.sdr_db += w * v.sdr_db;
    m.si_sdr_db += w * v.si_sdr_db;
    m.stoi_too_short = m.stoi_too_short || v.stoi_too_short;
    if (v.pesq.available) {
      if (pesq_weight == 0) {
        m.pesq = v.pesq;
        m.pesq.mos_lqo = 0;
        m.pesq_nb = m.pesq_nb_raw = 0;
      }
      pesq_weight += w;
      m.pesq.mos_lqo += w * v.pesq.mos_lqo;
      m.pesq_nb += w * v.pesq_nb;
      m.pesq_nb_raw += w * v.pesq_nb_raw;
    } else if (m.pesq.reason.empty()) {
      m.pesq.reason = v.pesq.reason;
    }
    if (v.pesq_cross_check && v.pesq_cross_check->available) {
      cross_weight += w;
      cross_sum += w * v.pesq_cross_check->mos_lqo;
    } else {
      cross_all = false;
    }
  }
  const double total = static_cast<double>(m.samples);
  m.stoi /= total;
  m.estoi /= total;
  m.sdr_db /= total;
  m.si_sdr_db /= total;
  if (pesq_weight > 0) {
    m.pesq.reason.clear();
    m.pesq.mos_lqo /= pesq_weight;
    m.pesq_nb /= pesq_weight;
    m.pesq_nb_raw /= pesq_weight;
  }
  if (scored.front()->values.pesq_cross_check) {
    m.pesq_cross_check = *scored.front()->values.pesq_cross_check;
    if (cross_all) m.pesq_cross_check->mos_lqo = cross_sum / cross_weight;
  }
  return m;
}

}  // namespace

MonoSignalReader::MonoSignalReader(const fs::path& path, int rate, const std::string& role)
    : role_(role), input_(open_mono(path, rate, role)), block_(static_cast<size_t>(rt::kBlockFrames)) {}

bool MonoSignalReader::refill() {
  float* planar[1] = {block_.data()};
  at_ = 0;
  have_ = input_.read(planar);
  return have_ > 0;
}

size_t MonoSignalReader::read(std::span<float> out) {
  size_t n = 0;
  while (n < out.size()) {
    if (at_ == have_ && !refill()) break;
    const size_t k = std::min(out.size() - n, have_ - at_);
    std::copy_n(block_.begin() + static_cast<std::ptrdiff_t>(at_), k, out.begin() + static_cast<std::ptrdiff_t>(n));
    at_ += k;
    n += k;
  }
  return n;
}

void MonoSignalReader::skip(int64_t n) {
  while (n > 0) {
    if (at_ == have_ && !refill()) return;
    const size_t k = static_cast<size_t>(std::min<int64_t>(n, static_cast<int64_t>(have_ - at_)));
    at_ += k;
    n -= static_cast<int64_t>(k);
  }
}

SegmentedMetrics score_in_segments(MonoSignalReader& ref, MonoSignalReader& deg, int64_t n, int rate, bool with_pesq,
                                   double segment_s, double t0_s) {
  SegmentedMetrics out;
  const int64_t per = segment_s > 0 ? std::max<int64_t>(1, std::llround(segment_s * rate)) : std::max<int64_t>(n, 1);
  const int64_t k = std::max<int64_t>(1, (n + per - 1) / per);
  std::vector<float> r, d;
  int64_t start = 0;
  for (int64_t i = 0; i < k; ++i) {
    const int64_t len = n / k + (i < n % k ? 1 : 0);
    r.resize(static_cast<size_t>(len));
    d.resize(static_cast<size_t>(len));
    const size_t got = std::min(ref.read(r), deg.read(d));
    r.resize(got);
    d.resize(got);
    ScoringSegment seg;
    seg.t0_s = t0_s + static_cast<double>(start) / rate;
    seg.t1_s = t0_s + static_cast<double>(start + static_cast<int64_t>(got)) / rate;
    start += len;
    std::string where = "the window";
    if (k > 1) where = std::string("[").append(seconds(seg.t0_s)).append(", ").append(seconds(seg.t1_s)).append(") s");
    if (got == 0 || all_zero(r)) {
      seg.scored = false;
      if (k > 1) out.notices.push_back("the " + ref.role() + " is silent in " + where + "; that segment is not scored");
    } else if (all_zero(d)) {
      seg.values = silent_degraded_metrics(r, d, rate, deg.role());
      out.notices.push_back("the " + deg.role() + " is silent in " + where + "; SDR and SI-SDR reported as -inf");
    } else {
      seg.values = compute_metrics(r, d, rate, with_pesq);
    }
    out.segments.push_back(std::move(seg));
  }
  out.overall = mean_of(out.segments);
  if (k > 1)
    out.notices.push_back("scored in " + std::to_string(k) + " segments of " + seconds(static_cast<double>(n / k) / rate) +
                          " s; the values are their length-weighted means");
  return out;
}

int64_t estimate_file_delay(const fs::path& ref_path, const fs::path& deg_path, int rate, int64_t max_delay, double segment_s) {
  MonoSignalReader ref(ref_path, rate, "reference"), deg(deg_path, rate, "degraded signal");
  const int64_t cap = segment_s > 0 ? std::llround(segment_s * rate) : std::numeric_limits<int64_t>::max();
  std::vector<float> r(static_cast<size_t>(std::min(ref.frames(), cap))), d(static_cast<size_t>(std::min(deg.frames(), cap)));
  r.resize(ref.read(r));
  d.resize(deg.read(d));
  return metrics::estimate_delay(r, d, max_delay);
}

nlohmann::json segments_json(const std::vector<ScoringSegment>& segments) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& s : segments) {
    nlohmann::json j = s.scored ? metrics_json(s.values) : nlohmann::json::object();
    j["t_s"] = {s.t0_s, s.t1_s};
    j["scored"] = s.scored;
    a.push_back(j);
  }
  return a;
}

}  // namespace masa::evaluation
