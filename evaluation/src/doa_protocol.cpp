#include "masa/evaluation/doa_protocol.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include "masa/audio_io/wav_file.hpp"
#include "masa/core/angles.hpp"
#include "masa/evaluation/segmented_scoring.hpp"
#include "masa/offline/offline_run.hpp"
#include "masa/runtime/array_config.hpp"
#include "masa/runtime/graph.hpp"
#include "masa/runtime/offline_executor.hpp"
#include "masa/runtime/set_config.hpp"

namespace masa::evaluation {

namespace fs = std::filesystem;
using rt::ConfigError;

namespace {

std::string number(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// Mean power of the target's image over its activity intervals: the simulator's reference for
// the sensor SNR (libs/sim scene.cpp). The 16 kHz image has the 48 kHz image's power.
double target_reference_power(const Scene& scene) {
  std::vector<std::pair<double, double>> active;
  for (const auto& src : scene.truth["sources"])
    if (src.value("id", "") == scene.target_id && src.contains("activity"))
      for (const auto& a : src["activity"]) active.emplace_back(a[0].get<double>(), a[1].get<double>());
  if (active.empty()) active.emplace_back(0.0, scene.duration_s);
  double sum = 0;
  size_t n = 0;
  std::vector<float> block(4096);
  for (const auto& [t0, t1] : active) {
    const auto a = static_cast<int64_t>(std::max(0.0, t0) * 16000.0);
    const auto b = std::min(scene.target_image_frames, static_cast<int64_t>(std::max(0.0, t1) * 16000.0));
    if (b <= a) continue;
    MonoSignalReader image(scene.target_image, 16000, "target image");
    image.skip(a);
    for (int64_t left = b - a; left > 0;) {
      const size_t got = image.read({block.data(), static_cast<size_t>(std::min<int64_t>(left, 4096))});
      if (got == 0) break;
      for (size_t i = 0; i < got; ++i) sum += static_cast<double>(block[i]) * block[i];
      n += got;
      left -= static_cast<int64_t>(got);
    }
  }
  return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

// What every run shares, read once.
struct Prepared {
  std::filesystem::path data_dir;
  rt::SetConfig set;
  audio_io::AudioData mixture;
  double noise_rms = 0;     // 0: the scene declares no sensor noise
  size_t run_frames = 0;
};

// /theta of one run, as (publication time, degrees).
struct ThetaTap : rt::OfflineObserver {
  std::vector<metrics::TimedAngle> theta;
  void on_published(const rt::TopicQueue& q, const void* m, const rt::TopicQueue::Entry& e) override {
    if (q.name() != "/theta") return;
    const auto j = q.type().to_json(m);
    theta.push_back({e.published.seconds(), j.at("data").get<double>()});
  }
};

std::vector<std::string> case_overrides(const Scene& scene, const ProtocolOptions& o, const ProtocolCase& c) {
  std::vector<std::string> ov = {"doaoptimizer.quality_type=" + c.quality, "doaoptimizer.eta=" + number(c.eta),
                                 "doaoptimizer.wait_for_qual=" + number(c.hop), "onlinesqa.hop=" + number(c.hop)};
  if (o.injection == Injection::Soundloc) {
    ov.push_back("soundloc.azimuth_offset=" + number(c.signed_error));
  } else {
    ov.push_back("doaoptimizer.initial_doa=" +
                 number(wrap180(metrics::truth_azimuth_at(scene.target_azimuth, c.offset_s) + c.signed_error)));
  }
  ov.insert(ov.end(), o.overrides.begin(), o.overrides.end());
  return ov;
}

rt::Graph case_graph(const Scene& scene, const ProtocolOptions& o, const Prepared& p, const ProtocolCase& c) {
  rt::GraphOptions gopt;
  gopt.data_dir = p.data_dir;
  for (const auto& ov : case_overrides(scene, o, c)) gopt.overrides.push_back(rt::parse_override(ov));
  gopt.input_channels = p.mixture.channels;
  return rt::build_graph(p.set, gopt);
}

bool is_good(double rms_deg, const ProtocolOptions& o) { return std::isfinite(rms_deg) && rms_deg <= o.good_within_deg; }

ProtocolResult run_case(const Scene& scene, const ProtocolOptions& o, const Prepared& p, const ProtocolCase& c) {
  rt::Graph graph = case_graph(scene, o, p, c);

  const size_t first = static_cast<size_t>(std::llround(c.offset_s * rt::kSampleRate));
  std::mt19937_64 rng(c.noise_seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<std::vector<float>> channels(static_cast<size_t>(p.mixture.channels));
  for (int ch = 0; ch < p.mixture.channels; ++ch) {
    auto& x = channels[static_cast<size_t>(ch)];
    x.resize(p.run_frames);
    for (size_t i = 0; i < p.run_frames; ++i)
      x[i] = p.mixture.samples[(first + i) * static_cast<size_t>(p.mixture.channels) + static_cast<size_t>(ch)] +
             static_cast<float>(p.noise_rms * gauss(rng));
  }

  rt::OfflineExecutor exec(graph, [](const std::string&) {});
  ThetaTap tap;
  exec.set_observer(&tap);
  rt::ConfigureContext ctx;
  ctx.data_dir = p.data_dir;
  ctx.info = [](const std::string&) {};
  ctx.warn = [](const std::string& s) { std::fprintf(stderr, "warning: %s\n", s.c_str()); };
  exec.start(ctx);
  exec.run(channels);
  exec.stop();

  ProtocolResult r;
  r.c = c;
  r.theta_values = static_cast<int>(tap.theta.size());
  r.rms_deg = scored_rms(tap.theta, scene.target_azimuth, c.offset_s, o.converge_share);
  r.good = is_good(r.rms_deg, o);
  return r;
}

}  // namespace

std::vector<ProtocolCase> protocol_cases(const ProtocolOptions& o, double duration_s) {
  if (o.qualities.empty() || o.hops.empty() || o.etas.empty() || o.errors.empty())
    throw ConfigError("doa-protocol: --quality, --th, --eta and --errors each need at least one value");
  for (const auto& q : o.qualities)
    if (q != "sdr" && q != "stoi") throw ConfigError("doa-protocol: --quality '" + q + "': expected sdr or stoi");
  for (double h : o.hops)
    if (!(h > 0 && h <= 10)) throw ConfigError("doa-protocol: --th " + number(h) + ": expected seconds in (0, 10]");
  for (double e : o.etas)
    if (!(e > 0 && e <= 10)) throw ConfigError("doa-protocol: --eta " + number(e) + ": expected a learning rate in (0, 10]");
  for (double e : o.errors)
    if (!(e >= 0 && e <= 90)) throw ConfigError("doa-protocol: --errors " + number(e) + ": expected degrees in [0, 90]");
  if (o.runs < 1) throw ConfigError("doa-protocol: --runs must be at least 1");
  if (!(o.offset_step_s >= 0)) throw ConfigError("doa-protocol: --offset-step must be >= 0 seconds");
  const double length = duration_s - (o.runs - 1) * o.offset_step_s;
  if (length < 20.0)
    throw ConfigError("doa-protocol: " + std::to_string(o.runs) + " runs " + number(o.offset_step_s) + " s apart leave " +
                      number(length) + " s per run of a " + number(duration_s) + " s scene (at least 20 s needed; lower --offset-step)");
  std::vector<ProtocolCase> cases;
  for (const auto& q : o.qualities)
    for (double h : o.hops)
      for (double eta : o.etas)
        for (double e : o.errors)
          for (int k = 0; k < o.runs; ++k) {
            ProtocolCase c;
            c.quality = q;
            c.hop = h;
            c.eta = eta;
            c.error = e;
            c.run = k;
            c.signed_error = k % 2 == 0 ? e : -e;  // both sides of the truth
            c.offset_s = k * o.offset_step_s;
            c.noise_seed = 1000003ull * static_cast<uint64_t>(k + 1) + static_cast<uint64_t>(std::llround(e * 16));
            cases.push_back(c);
          }
  return cases;
}

double scored_rms(const std::vector<metrics::TimedAngle>& theta, const std::vector<metrics::TimedAngle>& truth, double shift,
                  double converge_share) {
  if (theta.empty()) return std::nan("");
  const size_t skip = static_cast<size_t>(std::floor(converge_share * static_cast<double>(theta.size())));
  double sum = 0;
  size_t n = 0;
  for (size_t i = skip; i < theta.size(); ++i) {
    const double d = angular_difference(theta[i].deg, metrics::truth_azimuth_at(truth, theta[i].t + shift));
    sum += d * d;
    ++n;
  }
  return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : std::nan("");
}

std::vector<ProtocolResult> run_protocol(const Scene& scene, const ProtocolOptions& o, const std::vector<ProtocolCase>& cases,
                                         const std::function<void(const ProtocolResult&, size_t)>& progress) {
  Prepared p;
  p.data_dir = o.data_dir.empty() ? rt::default_data_dir() : o.data_dir;
  p.set = rt::load_set(o.set, p.data_dir);
  p.mixture = offline::load_input(scene.dir / "mixture.wav", [](const std::string& s) { std::fprintf(stderr, "%s\n", s.c_str()); });
  const double max_offset = cases.empty() ? 0.0 : std::max_element(cases.begin(), cases.end(), [](auto& a, auto& b) {
                                                    return a.offset_s < b.offset_s;
                                                  })->offset_s;
  const size_t skip = static_cast<size_t>(std::llround(max_offset * rt::kSampleRate));
  if (skip >= static_cast<size_t>(p.mixture.frames())) throw ConfigError("doa-protocol: the scene is shorter than the largest start offset");
  p.run_frames = p.mixture.frames() - skip;
  if (scene.truth.contains("noise") && scene.truth["noise"].contains("sensor_snr_db") && scene.truth["noise"]["sensor_snr_db"].is_number()) {
    const double snr = scene.truth["noise"]["sensor_snr_db"].get<double>();
    p.noise_rms = std::sqrt(target_reference_power(scene) / std::pow(10.0, snr / 10.0)) * scene.truth.value("output_gain", 1.0);
  }
  // Check the set and the overrides once, before any work (a bad one fails every run alike).
  if (!cases.empty()) {
    const rt::Graph g = case_graph(scene, o, p, cases.front());
    bool has_optimizer = false;
    for (const auto& h : g.agents) has_optimizer = has_optimizer || h->type() == "doaoptimizer";
    if (!has_optimizer) throw ConfigError("doa-protocol: set '" + o.set + "' has no doaoptimizer agent (use DOACorrection or DOACorrectionMix)");
  }

  std::vector<ProtocolResult> results(cases.size());
  const int jobs = std::max(1, std::min<int>(o.jobs, static_cast<int>(cases.size())));
  if (jobs == 1) {
    for (size_t i = 0; i < cases.size(); ++i) {
      results[i] = run_case(scene, o, p, cases[i]);
      if (progress) progress(results[i], i + 1);
    }
    return results;
  }
  // Worker threads: worker j runs cases j, j + jobs, …. Each case builds its own graph and
  // shares only the scene (read-only); every FFTW plan of the process is made under the one
  // planner lock (dsp::fftw_planner_mutex), which is what once made this need processes.
  std::vector<std::string> failures(static_cast<size_t>(jobs));
  std::mutex progress_mutex;
  std::vector<std::thread> workers;
  for (int j = 0; j < jobs; ++j) {
    workers.emplace_back([&, j] {
      try {
        for (size_t i = static_cast<size_t>(j); i < cases.size(); i += static_cast<size_t>(jobs)) {
          results[i] = run_case(scene, o, p, cases[i]);
          if (progress) {
            std::lock_guard<std::mutex> lock(progress_mutex);
            progress(results[i], i + 1);
          }
        }
      } catch (const std::exception& e) {
        failures[static_cast<size_t>(j)] = e.what();
      }
    });
  }
  for (auto& w : workers) w.join();
  for (const auto& f : failures)
    if (!f.empty()) throw ConfigError("doa-protocol: " + f);
  return results;
}

nlohmann::json protocol_json(const Scene& scene, const ProtocolOptions& o, const std::vector<ProtocolResult>& results) {
  nlohmann::json j;
  j["scene"] = fs::absolute(scene.dir).string();
  j["set"] = o.set;
  j["injection"] = o.injection == Injection::Soundloc ? "soundloc" : "start";
  j["runs"] = o.runs;
  j["offset_step_s"] = o.offset_step_s;
  j["run_length_s"] = scene.duration_s - (o.runs - 1) * o.offset_step_s;
  j["good_within_deg"] = o.good_within_deg;
  j["converge_share"] = o.converge_share;
  j["overrides"] = o.overrides;
  j["errors"] = o.errors;
  // Group by (quality, hop, eta) in the order the cases were made.
  std::vector<std::tuple<std::string, double, double>> keys;
  std::map<std::tuple<std::string, double, double>, std::map<double, std::vector<const ProtocolResult*>>> groups;
  for (const auto& r : results) {
    const auto key = std::make_tuple(r.c.quality, r.c.hop, r.c.eta);
    if (!groups.count(key)) keys.push_back(key);
    groups[key][r.c.error].push_back(&r);
  }
  nlohmann::json combos = nlohmann::json::array();
  for (const auto& key : keys) {
    nlohmann::json c;
    c["quality"] = std::get<0>(key);
    c["th"] = std::get<1>(key);
    c["eta"] = std::get<2>(key);
    double good_sum = 0;
    for (double e : o.errors) {
      const auto& runs = groups[key][e];
      int good = 0;
      double rms_sum = 0;
      int finite = 0;
      nlohmann::json rms = nlohmann::json::array();
      for (const auto* r : runs) {
        good += r->good ? 1 : 0;
        if (std::isfinite(r->rms_deg)) {
          rms_sum += r->rms_deg;
          ++finite;
        }
        rms.push_back(std::isfinite(r->rms_deg) ? nlohmann::json(r->rms_deg) : nlohmann::json());
      }
      c["per_error"].push_back({{"error", e},
                                {"good", good},
                                {"mean_rms", finite > 0 ? nlohmann::json(rms_sum / finite) : nlohmann::json()},
                                {"rms", rms}});
      good_sum += good;
    }
    c["average_good"] = good_sum / static_cast<double>(o.errors.size());
    combos.push_back(c);
  }
  j["combinations"] = combos;
  return j;
}

std::string protocol_markdown(const nlohmann::json& j) {
  std::ostringstream s;
  char buf[64];
  s << "Set " << j["set"].get<std::string>() << ", θ_est error injected at "
    << (j["injection"] == "soundloc" ? "soundloc (azimuth_offset, whole run)" : "the optimizer's start (initial_doa)") << "; "
    << j["runs"].get<int>() << " runs per error, " << j["run_length_s"].get<double>() << " s each, starts "
    << j["offset_step_s"].get<double>() << " s apart; good = RMS of the last "
    << std::lround(100.0 * (1.0 - j["converge_share"].get<double>())) << " % of θ_corr values within ±"
    << j["good_within_deg"].get<double>() << "°.\n\n";
  // Ranked by average good runs, per quality type.
  std::vector<std::string> qualities;
  for (const auto& c : j["combinations"])
    if (std::find(qualities.begin(), qualities.end(), c["quality"].get<std::string>()) == qualities.end())
      qualities.push_back(c["quality"].get<std::string>());
  for (const auto& q : qualities) {
    std::vector<nlohmann::json> rows;
    for (const auto& c : j["combinations"])
      if (c["quality"] == q) rows.push_back(c);
    std::stable_sort(rows.begin(), rows.end(),
                     [](const auto& a, const auto& b) { return a["average_good"].template get<double>() > b["average_good"].template get<double>(); });
    s << "Quality " << q << " — good runs out of " << j["runs"].get<int>() << " per initial θ_est error (mean RMS error, °):\n\n";
    s << "| t_h (s) | η |";
    for (const auto& e : j["errors"]) s << " " << e.get<double>() << "° |";
    s << " average good |\n|---|---|";
    for (size_t k = 0; k < j["errors"].size(); ++k) s << "---|";
    s << "---|\n";
    for (const auto& c : rows) {
      std::snprintf(buf, sizeof buf, "| %.1f | %.2f |", c["th"].get<double>(), c["eta"].get<double>());
      s << buf;
      for (const auto& pe : c["per_error"]) {
        if (pe["mean_rms"].is_null())
          std::snprintf(buf, sizeof buf, " %d (–) |", pe["good"].get<int>());
        else
          std::snprintf(buf, sizeof buf, " %d (%.1f) |", pe["good"].get<int>(), pe["mean_rms"].get<double>());
        s << buf;
      }
      std::snprintf(buf, sizeof buf, " %.2f |\n", c["average_good"].get<double>());
      s << buf;
    }
    s << "\n";
  }
  return s.str();
}

}  // namespace masa::evaluation
