#include "quality_dataset.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <numeric>
#include <random>

#include "enhancer_evaluation.hpp"
#include "masa/enhancement/demucs.hpp"
#include "masa/enhancement/lstm_mask.hpp"
#include "masa/metrics/si_sdr.hpp"
#include "masa/nn/safetensors.hpp"
#include "masa/metrics/stoi.hpp"
#include "masa/sim/noise.hpp"

namespace masa::training {

namespace {

void add_windows(const QualityDatasetOptions& o, const std::vector<float>& clean, const std::vector<float>& x,
                 const std::vector<sim::Interval>& activity, const std::string& kind, double error, uint64_t seed,
                 std::vector<QualityWindow>& out) {
  const auto w = static_cast<size_t>(o.window);
  for (size_t at = 0; at + w <= x.size(); at += static_cast<size_t>(o.hop)) {
    const double t0 = static_cast<double>(at) / kModelRate;
    if (activity_share(activity, t0, t0 + static_cast<double>(w) / kModelRate) < o.min_speech) continue;
    std::span<const float> c(clean.data() + at, w), y(x.data() + at, w);
    QualityWindow q;
    q.samples.assign(y.begin(), y.end());
    q.stoi = metrics::stoi(c, y, kModelRate);
    q.si_sdr_db = std::clamp(metrics::si_sdr(c, y), o.si_sdr_clip_min, o.si_sdr_clip_max);
    if (!std::isfinite(q.stoi) || !std::isfinite(q.si_sdr_db)) continue;
    q.kind = kind;
    q.steering_error_deg = error;
    q.scene_seed = seed;
    q.start = at;
    out.push_back(std::move(q));
  }
}

struct LabelledEnhancer {
  std::filesystem::path path;
  std::string kind;  // the architecture
  bool two_inputs = false;
};

std::vector<LabelledEnhancer> labelled_enhancers(const QualityDatasetOptions& o) {
  std::vector<LabelledEnhancer> out;
  for (const auto& p : o.enhancers) {
    const auto arch = nn::SafeTensors::load(p).meta("architecture");
    const bool two = arch == enhancement::kArchDemucsMix || arch == enhancement::kArchLstmMaskMix;
    if (!two && arch != enhancement::kArchDemucs && arch != enhancement::kArchLstmMask)
      throw std::invalid_argument(p.string() + ": architecture '" + arch + "' is not an enhancer");
    out.push_back({p, arch, two});
  }
  return out;
}

}  // namespace

std::vector<double> default_training_offsets() {
  std::vector<double> v{0.0};
  for (double d : {2.5, 5.0, 7.5, 10.0, 15.0, 20.0, 30.0}) {
    v.push_back(-d);
    v.push_back(d);
  }
  return v;
}

std::vector<std::vector<size_t>> steering_groups(const std::vector<QualityWindow>& windows) {
  std::map<std::tuple<uint64_t, std::string, size_t>, std::vector<size_t>> by_key;
  for (size_t i = 0; i < windows.size(); ++i)
    if (windows[i].steered()) by_key[{windows[i].scene_seed, windows[i].kind, windows[i].start}].push_back(i);
  std::vector<std::vector<size_t>> out;
  for (auto& [k, v] : by_key)
    if (v.size() >= 2) out.push_back(std::move(v));
  return out;
}

std::vector<QualityWindow> quality_windows(const QualityDatasetOptions& o, uint64_t seed,
                                           const sim::SignalProvider& provider) {
  std::mt19937_64 rng(derive_seed(seed, 0x7165, 0));
  std::vector<QualityWindow> out;
  const auto enhancers = labelled_enhancers(o);
  bool need_interference = false;
  for (const auto& e : enhancers) need_interference = need_interference || e.two_inputs;
  ExampleOptions eo = o.examples;
  eo.interference = need_interference;
  eo.min_steering_error_deg = eo.max_steering_error_deg = 0.0;
  eo.extra_steering_errors_deg.clear();
  if (o.steering_offsets_deg.empty()) {
    for (int e = 1; e < o.steering_errors; ++e) {
      const double err = std::uniform_real_distribution<double>(0.0, o.max_steering_error_deg)(rng);
      eo.extra_steering_errors_deg.push_back((rng() & 1) ? err : -err);
    }
  } else {
    std::uniform_real_distribution<double> jitter(-o.steering_jitter_deg, o.steering_jitter_deg);
    for (double off : o.steering_offsets_deg)
      if (off != 0.0) eo.extra_steering_errors_deg.push_back(off + jitter(rng));
  }
  TrainingExample ex = make_training_example(eo, seed, provider);
  const std::vector<float>& clean = ex.clean;
  const std::vector<float>& mic = ex.reference_mic;
  const std::vector<sim::Interval>& activity = ex.activity;
  ex.extra_beams.insert(ex.extra_beams.begin(), SteeredBeam{0.0, ex.target_beam, ex.interference_beam});
  for (const SteeredBeam& b : ex.extra_beams) {
    const double err = b.steering_error_deg;
    add_windows(o, clean, b.target, activity, "beam", err, seed, out);
    for (const auto& e : enhancers)
      add_windows(o, clean, enhance_blocks(e.path, b.target, e.two_inputs ? b.interference : std::vector<float>{}, o.block),
                  activity, e.kind, err, seed, out);
  }
  add_windows(o, clean, mic, activity, "mic", 0.0, seed, out);
  // Clean speech with white or pink noise at a random SNR, and the clean image itself, so the
  // estimator also sees the top of both scales.
  const double snr = std::uniform_real_distribution<double>(o.noisy_snr_min_db, o.noisy_snr_max_db)(rng);
  auto noise = (rng() & 1) ? sim::white_noise(clean.size(), rng()) : sim::pink_noise(clean.size(), kModelRate, rng());
  double ps = 0, pn = 0;
  for (size_t i = 0; i < clean.size(); ++i) {
    ps += static_cast<double>(clean[i]) * clean[i];
    pn += static_cast<double>(noise[i]) * noise[i];
  }
  const double g = pn > 0 ? std::sqrt(ps / pn * std::pow(10.0, -snr / 10.0)) : 0.0;
  std::vector<float> noisy(clean.size());
  for (size_t i = 0; i < clean.size(); ++i) noisy[i] = clean[i] + static_cast<float>(g * noise[i]);
  add_windows(o, clean, noisy, activity, "noisy", 0.0, seed, out);
  add_windows(o, clean, clean, activity, "clean", 0.0, seed, out);
  return out;
}

std::vector<QualityWindow> quality_dataset(const QualityDatasetOptions& o, uint64_t seed, uint64_t stream,
                                           size_t scenes, int threads, const ProviderFactory& providers) {
  std::vector<std::vector<QualityWindow>> per_scene(scenes);
  for_each_parallel(scenes, threads, providers, [&](size_t i, const sim::SignalProvider& provider) {
    per_scene[i] = quality_windows(o, derive_seed(seed, stream, i), provider);
  });
  std::vector<QualityWindow> out;
  for (auto& s : per_scene)
    for (auto& w : s) out.push_back(std::move(w));
  return out;
}

namespace {
std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<size_t> idx(v.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (size_t i = 0; i < idx.size();) {
    size_t j = i;
    while (j + 1 < idx.size() && v[idx[j + 1]] == v[idx[i]]) ++j;
    const double avg = 0.5 * static_cast<double>(i + j) + 1.0;
    for (size_t k = i; k <= j; ++k) r[idx[k]] = avg;
    i = j + 1;
  }
  return r;
}
}  // namespace

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const size_t n = std::min(a.size(), b.size());
  if (n < 2) return NAN;
  double ma = 0, mb = 0;
  for (size_t i = 0; i < n; ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= static_cast<double>(n);
  mb /= static_cast<double>(n);
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

double spearman(const std::vector<double>& a, const std::vector<double>& b) { return pearson(ranks(a), ranks(b)); }

double mean_group_spearman(const std::vector<std::vector<size_t>>& groups, const std::vector<double>& pred,
                           const std::vector<double>& truth) {
  double sum = 0;
  int n = 0;
  for (const auto& g : groups) {
    if (g.size() < 3) continue;
    std::vector<double> a, b;
    for (size_t i : g) {
      a.push_back(pred[i]);
      b.push_back(truth[i]);
    }
    const double r = spearman(a, b);
    if (std::isfinite(r)) {
      sum += r;
      ++n;
    }
  }
  return n > 0 ? sum / n : NAN;
}

}  // namespace masa::training
