#include "masa/evaluation/scene_eval.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "masa/audio_io/wav_file.hpp"
#include "masa/evaluation/segmented_scoring.hpp"
#include "masa/offline/offline_run.hpp"
#include "masa/runtime/agent.hpp"
#include "masa/runtime/array_config.hpp"
#include "masa/runtime/set_config.hpp"
#include "masa/scene_truth/scene_truth.hpp"

namespace masa::evaluation {

namespace fs = std::filesystem;
using rt::ConfigError;

namespace {

constexpr int kRate16 = 16000;
constexpr const char* kJackAudio = "jack_msgs/msg/JackAudio";

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw ConfigError(p.string() + ": cannot read");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(p.string() + ": not valid JSON (" + e.what() + ")");
  }
}

}  // namespace

EvalWindow parse_window(const std::string& text) {
  EvalWindow w;
  w.text = text;
  auto number = [&](const std::string& s) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v) || v < 0)
      throw ConfigError("--window " + text + ": expected all, last:SECONDS, first:SECONDS or FROM:TO (seconds >= 0)");
    return v;
  };
  if (text == "all") return w;
  const auto colon = text.find(':');
  if (colon == std::string::npos) number("");
  const std::string head = text.substr(0, colon), tail = text.substr(colon + 1);
  if (head == "last" || head == "first") {
    w.kind = head == "last" ? EvalWindow::Kind::Last : EvalWindow::Kind::First;
    w.a = number(tail);
    if (w.a <= 0) throw ConfigError("--window " + text + ": the length must be positive");
  } else {
    w.kind = EvalWindow::Kind::Range;
    w.a = number(head);
    w.b = number(tail);
    if (w.b <= w.a) throw ConfigError("--window " + text + ": FROM must be less than TO");
  }
  return w;
}

Scene load_scene(const fs::path& dir) {
  Scene s;
  s.dir = dir;
  if (!fs::is_directory(dir)) throw ConfigError(dir.string() + ": not a scene directory (see docs/scene_format.md)");
  const fs::path truth_path = dir / "truth.json";
  scene::SceneTruth truth;
  try {
    truth = scene::read_truth(truth_path);
  } catch (const scene::TruthError& e) {
    throw ConfigError(e.what());
  }
  s.truth = truth.document;
  const scene::TruthSource* target = truth.target();
  if (target == nullptr) throw ConfigError(truth_path.string() + ": no source has \"role\": \"target\"; masa eval scores the target");
  if (target->id.empty()) throw ConfigError(truth_path.string() + ": the target source needs an id");
  s.target_id = target->id;
  if (target->azimuth.empty())
    throw ConfigError(truth_path.string() + ": sources[" + s.target_id + "].azimuth must be a non-empty list of [t, degrees]");
  s.target_azimuth = target->azimuth;
  const fs::path mixture = dir / "mixture.wav";
  const auto info = audio_io::read_audio_info(mixture);
  s.duration_s = static_cast<double>(info.frames) / info.sample_rate;
  s.target_image = dir / "refs" / (s.target_id + ".image.16k.wav");
  const auto img = audio_io::read_audio_info(s.target_image);
  if (img.channels != 1 || img.sample_rate != kRate16)
    throw ConfigError(s.target_image.string() + ": expected mono 16 kHz, got " + std::to_string(img.channels) + " channel(s) at " +
                      std::to_string(img.sample_rate) + " Hz");
  s.target_image_frames = img.frames;
  return s;
}

int64_t audio_path_latency(const nlohmann::json& manifest, const fs::path& set_source) {
  const auto& set = manifest.at("set");
  std::map<std::string, int64_t> own;
  for (const auto& a : set.at("agents")) own[a.at("name").get<std::string>()] = a.value("latency_samples", int64_t{0});
  std::map<std::string, std::set<std::string>> preds;
  std::set<std::string> sinks;  // publishers of /jackaudio_filtered
  if (set.contains("topics")) {
    for (const auto& t : set["topics"]) {
      if (t.value("type", "") != kJackAudio) continue;
      const auto pubs = t.value("publishers", nlohmann::json::array());
      if (t.value("name", "") == "/jackaudio_filtered")
        for (const auto& p : pubs) sinks.insert(p.get<std::string>());
      for (const auto& sub : t.value("subscribers", nlohmann::json::array()))
        for (const auto& p : pubs) preds[sub.get<std::string>()].insert(p.get<std::string>());
    }
  }
  if (!set_source.empty() && fs::exists(set_source)) {
    // The set file ran a moment ago, so it parses; should it have changed since, the topics
    // alone still give the JackAudio part of the path.
    try {
      const rt::SetConfig cfg = rt::load_set(set_source.string(), {});
      for (const auto& e : cfg.audio) {
        const auto from_agent = e.from.substr(0, e.from.find_first_of(".["));
        const auto to_agent = e.to.substr(0, e.to.find('.'));
        if (from_agent != "input" && own.count(from_agent)) preds[to_agent].insert(from_agent);
      }
    } catch (const ConfigError&) {
    }
  }
  std::map<std::string, int64_t> memo;
  std::set<std::string> visiting;
  std::function<int64_t(const std::string&)> path = [&](const std::string& a) -> int64_t {
    if (auto it = memo.find(a); it != memo.end()) return it->second;
    if (!visiting.insert(a).second) return 0;  // an audio feedback loop: count it once
    int64_t best = 0;
    for (const auto& p : preds[a]) best = std::max(best, path(p));
    visiting.erase(a);
    return memo[a] = own[a] + best;
  };
  int64_t latency = 0;
  for (const auto& s : sinks) latency = std::max(latency, path(s));
  return latency;
}

namespace {

std::vector<metrics::TimedAngle> read_theta(const fs::path& p) {
  std::vector<metrics::TimedAngle> out;
  std::ifstream in(p);
  if (!in) return out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    try {
      const auto j = nlohmann::json::parse(line);
      out.push_back({j.at("t").get<double>(), j.at("msg").at("data").get<double>()});
    } catch (const nlohmann::json::exception& e) {
      throw ConfigError(p.string() + ": line " + std::to_string(n) + ": expected {\"t\", \"msg\": {\"data\"}} (" + e.what() + ")");
    }
  }
  return out;
}

}  // namespace

SetScore score_run(const Scene& scene, const fs::path& run_dir, const EvalWindow& window, const ScoreOptions& options) {
  SetScore r;
  r.run_dir = run_dir;
  const nlohmann::json manifest = read_json(run_dir / "manifest.json");
  r.set = manifest.at("set").value("name", run_dir.filename().string());
  r.latency_48k = audio_path_latency(manifest, manifest.at("set").value("source", ""));
  r.latency_16k = static_cast<int64_t>(std::llround(static_cast<double>(r.latency_48k) / 3.0));

  double t0 = 0, t1 = scene.duration_s;
  switch (window.kind) {
    case EvalWindow::Kind::All: break;
    case EvalWindow::Kind::Last: t0 = std::max(0.0, scene.duration_s - window.a); break;
    case EvalWindow::Kind::First: t1 = std::min(scene.duration_s, window.a); break;
    case EvalWindow::Kind::Range: t0 = window.a, t1 = std::min(scene.duration_s, window.b); break;
  }
  if (!(t1 > t0))
    throw ConfigError("--window " + window.text + ": empty for a scene of " + format_value(scene.duration_s, 3) + " s");

  // DOA over the window.
  const fs::path theta = run_dir / "topics" / "theta.jsonl";
  const auto est = read_theta(theta);
  if (!est.empty()) {
    r.doa = metrics::doa_error(est, scene.target_azimuth, {.t0 = t0, .t1 = t1, .step_s = 0.001, .within_deg = 5.0});
  } else {
    r.notices.push_back(r.set + ": no /theta messages (" + theta.string() + "); DOA error unavailable");
  }

  // Speech metrics on the aligned pair, read and scored in segments (recordings of any length).
  const fs::path enhanced_path = run_dir / "topics" / (options.stream + ".wav");
  if (!fs::exists(enhanced_path))
    throw ConfigError(enhanced_path.string() + ": missing; set " + r.set + " must publish /" + options.stream + " (16 kHz speech)");
  const auto enh = audio_io::read_audio_info(enhanced_path);
  if (enh.channels != 1 || enh.sample_rate != kRate16)
    throw ConfigError(enhanced_path.string() + ": expected mono 16 kHz");
  // The declared latency is when samples are published, not where their content lands in the
  // recorded stream (demucs keeps sample positions, the beamformer's window shifts them by one
  // hop): the content delay is measured within [0, declared latency + one block].
  const int64_t d =
      estimate_file_delay(scene.target_image, enhanced_path, kRate16, r.latency_16k + kRate16 / 16, options.segment_s);
  r.content_delay_16k = d;
  int64_t a = std::llround(t0 * kRate16), b = std::llround(t1 * kRate16);
  b = std::min<int64_t>(b, scene.target_image_frames);
  const int64_t avail = enh.frames - d;
  if (b > avail) {
    r.notices.push_back(r.set + ": the enhanced stream ends " + format_value(static_cast<double>(b - avail) / kRate16, 3) +
                        " s before the window (content delay " + std::to_string(d) + " samples at 16 kHz); window cut short");
    b = avail;
  }
  if (b - a < kRate16 / 4)
    throw ConfigError(enhanced_path.string() + ": less than 0.25 s of enhanced audio in the window " + window.text);
  r.t0 = static_cast<double>(a) / kRate16;
  r.t1 = static_cast<double>(b) / kRate16;
  MonoSignalReader ref(scene.target_image, kRate16, "target image"), ys(enhanced_path, kRate16, "enhanced output");
  ref.skip(a);
  ys.skip(a + d);
  auto scored = score_in_segments(ref, ys, b - a, kRate16, options.with_pesq, options.segment_s, r.t0);
  if (scored.overall.samples == 0)
    throw ConfigError(scene.dir.string() + ": the target image is silent in the window " + window.text);
  for (const auto& n : scored.notices) r.notices.push_back(r.set + ": " + n);
  r.speech = std::move(scored.overall);
  if (scored.segments.size() > 1) r.segments = std::move(scored.segments);
  return r;
}

std::vector<std::vector<std::string>> overrides_per_set(const std::vector<std::string>& sets,
                                                        const std::vector<std::string>& overrides, const fs::path& data_dir) {
  std::vector<rt::SetConfig> configs;
  for (const auto& s : sets) configs.push_back(rt::load_set(s, data_dir.empty() ? rt::default_data_dir() : data_dir));
  std::vector<std::vector<std::string>> out(sets.size());
  for (const auto& text : overrides) {
    const rt::ParamOverride o = rt::parse_override(text);
    bool used = false;
    for (size_t i = 0; i < configs.size(); ++i) {
      for (const auto& a : configs[i].agents) {
        if (a.name != o.agent) continue;
        out[i].push_back(text);
        used = true;
        break;
      }
    }
    if (!used) {
      std::string names;
      for (const auto& c : configs) names += (names.empty() ? "" : ", ") + c.name;
      throw ConfigError("--set " + text + ": none of the sets (" + names + ") has an agent named '" + o.agent + "'");
    }
  }
  return out;
}

SetScore run_and_score_set(const Scene& scene, const std::string& set, const fs::path& run_dir, const EvalWindow& window,
                           const SetRunOptions& options) {
  offline::OfflineRunRequest req;
  req.set = set;
  req.input = scene.dir / "mixture.wav";
  req.out = run_dir;
  req.overrides = options.overrides;
  req.overwrite = true;
  req.progress = options.progress;
  req.data_dir = options.data_dir;
  const nlohmann::json manifest = offline::run_offline(req);
  SetScore score = score_run(scene, run_dir, window, {.with_pesq = options.with_pesq, .segment_s = options.segment_s});
  score.run_wall_s = manifest.value("wall_seconds", 0.0);
  return score;
}

std::string eval_markdown(const std::vector<SetScore>& rows, const Scene& scene, const EvalWindow& window) {
  std::ostringstream o;
  o << "Scene " << scene.dir.string() << " (" << format_value(scene.duration_s, 1) << " s), window " << window.text << "\n\n";
  o << "| set | avg DOA error (°) | STOI | PESQ | SDR (dB) | ESTOI | SI-SDR (dB) | median DOA error (°) | within ±5° |\n";
  o << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    o << "| " << r.set << " | " << (r.doa ? format_value(r.doa->mean_abs_deg, 2) : "n/a") << " | " << format_value(r.speech.stoi, 3)
      << " | " << (r.speech.pesq.available ? format_value(r.speech.pesq.mos_lqo, 2) : "n/a") << " | "
      << format_value(r.speech.sdr_db, 2) << " | " << format_value(r.speech.estoi, 3) << " | " << format_value(r.speech.si_sdr_db, 2)
      << " | " << (r.doa ? format_value(r.doa->median_abs_deg, 2) : "n/a") << " | "
      << (r.doa ? format_value(100.0 * r.doa->within_share, 1) + " %" : "n/a") << " |\n";
  }
  bool any_pesq_missing = false;
  for (const auto& r : rows) any_pesq_missing = any_pesq_missing || !r.speech.pesq.available;
  if (any_pesq_missing && !rows.empty()) o << "\nPESQ n/a: " << rows.front().speech.pesq.reason << "\n";
  return o.str();
}

nlohmann::json eval_json(const std::vector<SetScore>& rows, const Scene& scene, const EvalWindow& window) {
  nlohmann::json j;
  j["scene"] = scene.dir.string();
  j["duration_s"] = scene.duration_s;
  j["target"] = scene.target_id;
  j["window"] = window.text;
  j["sets"] = nlohmann::json::array();
  for (const auto& r : rows) {
    nlohmann::json s = metrics_json(r.speech);
    s["set"] = r.set;
    s["run_dir"] = r.run_dir.string();
    s["latency_samples_48k"] = r.latency_48k;
    s["latency_samples_16k"] = r.latency_16k;
    s["content_delay_samples_16k"] = r.content_delay_16k;
    s["speech_window_s"] = {r.t0, r.t1};
    if (r.doa) {
      auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
      s["doa"] = {{"mean_abs_deg", num(r.doa->mean_abs_deg)}, {"median_abs_deg", num(r.doa->median_abs_deg)},
                  {"within_5deg_share", r.doa->within_share}, {"coverage", r.doa->coverage}};
    } else {
      s["doa"] = nullptr;
    }
    if (!r.segments.empty()) s["segments"] = segments_json(r.segments);
    s["notices"] = r.notices;
    j["sets"].push_back(s);
  }
  return j;
}

}  // namespace masa::evaluation
