#include "scene_eval.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <stdexcept>

#include "masa/audio_io/wav_file.hpp"
#include "masa/core/angles.hpp"
#include "masa/runtime/array_config.hpp"
#include "masa/runtime/graph.hpp"
#include "masa/runtime/offline_executor.hpp"
#include "masa/runtime/set_config.hpp"

namespace masa::test {

namespace {

struct Truth {
  std::string id, role, cls;
  std::vector<std::pair<double, double>> knots;
  std::vector<std::pair<double, double>> activity;
  double azimuth(double t) const {
    if (knots.empty()) return 0.0;
    if (t <= knots.front().first) return wrap180(knots.front().second);
    for (size_t i = 1; i < knots.size(); ++i) {
      if (t <= knots[i].first) {
        const auto& a = knots[i - 1];
        const auto& b = knots[i];
        const double f = b.first > a.first ? (t - a.first) / (b.first - a.first) : 1.0;
        return wrap180(a.second + f * (b.second - a.second));
      }
    }
    return wrap180(knots.back().second);
  }
  bool active(double t) const {
    for (const auto& [t0, t1] : activity)
      if (t >= t0 && t <= t1) return true;
    return false;
  }
};

struct Recorder : rt::OfflineObserver {
  std::vector<std::pair<double, msg::Tracks>> frames;
  void on_published(const rt::TopicQueue& q, const void* m, const rt::TopicQueue::Entry& e) override {
    if (q.name() == "/masa/tracks") frames.emplace_back(e.published.seconds(), *static_cast<const msg::Tracks*>(m));
  }
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(std::floor(p * static_cast<double>(v.size() - 1) + 0.5)));
  return v[i];
}

}  // namespace

nlohmann::json SceneEvalResult::to_json() const {
  nlohmann::json j{{"preset", preset}, {"duration_s", duration_s}, {"from_s", from_s}, {"frames", frames},
                   {"frame_period_s", frame_period_s}, {"distinct_track_ids", distinct_track_ids}};
  for (const auto& s : sources) {
    j["sources"].push_back({{"id", s.id}, {"role", s.role}, {"class", s.cls}, {"active_frames", s.active_frames},
                            {"detected_frames", s.detected_frames}, {"detection_rate", s.detection_rate()},
                            {"error_frames", s.error_frames}, {"mean_error_deg", s.mean_error},
                            {"median_error_deg", s.median_error}, {"p90_error_deg", s.p90_error},
                            {"seconds_tracked", s.seconds_tracked}});
  }
  return j;
}

SceneEvalResult evaluate_scene(const SceneEvalRequest& req) {
  const auto truth_path = req.scene / "truth.json";
  std::ifstream in(truth_path);
  if (!in) throw std::runtime_error(truth_path.string() + ": cannot read");
  const nlohmann::json tj = nlohmann::json::parse(in);
  std::vector<Truth> truth;
  for (const auto& s : tj.at("sources")) {
    Truth t;
    t.id = s.value("id", "");
    t.role = s.value("role", "");
    t.cls = s.value("class", "");
    for (const auto& k : s.at("azimuth")) t.knots.emplace_back(k.at(0).get<double>(), k.at(1).get<double>());
    for (const auto& a : s.at("activity")) t.activity.emplace_back(a.at(0).get<double>(), a.at(1).get<double>());
    truth.push_back(std::move(t));
  }
  ArrayGeometry array;
  array.name = tj.at("array").value("name", "scene");
  array.speed_of_sound = tj.at("array").value("speed_of_sound", kSpeedOfSound);
  for (const auto& m : tj.at("array").at("mics")) {
    MicPosition p;
    p.x = m.at(0).get<double>();
    p.y = m.at(1).get<double>();
    p.z = m.size() > 2 ? m.at(2).get<double>() : 0.0;
    array.mics.push_back(p);
  }

  const auto audio = audio_io::read_audio(req.scene / "mixture.wav");
  if (audio.sample_rate != rt::kSampleRate) throw std::runtime_error("mixture.wav must be 48 kHz");
  std::vector<std::vector<float>> channels;
  for (int c = 0; c < audio.channels; ++c) channels.push_back(audio.channel(c));

  rt::GraphOptions o;
  o.data_dir = rt::default_data_dir();
  o.input_channels = audio.channels;
  for (const auto& ov : req.overrides) o.overrides.push_back(rt::parse_override(ov));
  auto set = rt::load_set(req.set, o.data_dir);
  set.array.clear();  // the scene's array, not the set's
  rt::Graph g = rt::build_graph(set, o);
  g.array = array;
  Recorder rec;
  rt::OfflineExecutor exec(g);
  exec.set_observer(&rec);
  exec.start({});
  if (!req.mask_hz.empty()) {
    msg::Frequencies f;
    for (float v : req.mask_hz) f.w.push_back(v);
    f.size = static_cast<uint16_t>(f.w.size());
    for (auto& h : g.agents)
      for (auto& s : h->declaration().subscriptions())
        if (s->topic() == "/doafrequencies") s->deliver(&f, rt::MessageInfo{});
  }
  exec.run(channels);
  exec.stop();

  SceneEvalResult r;
  r.preset = tj.value("preset", "");
  r.duration_s = static_cast<double>(audio.frames()) / audio.sample_rate;
  r.from_s = req.from_s < 0 ? std::max(0.0, r.duration_s + req.from_s) : req.from_s;
  // Timers fire at block starts: the mean spacing, not the first gap, is the frame period.
  if (rec.frames.size() >= 2) {
    r.frame_period_s = (rec.frames.back().first - rec.frames.front().first) / static_cast<double>(rec.frames.size() - 1);
  }
  std::set<uint32_t> ids;
  std::vector<std::vector<double>> errors(truth.size());
  r.sources.resize(truth.size());
  for (size_t i = 0; i < truth.size(); ++i) {
    r.sources[i].id = truth[i].id;
    r.sources[i].role = truth[i].role;
    r.sources[i].cls = truth[i].cls;
  }
  for (const auto& [t, m] : rec.frames) {
    if (t < r.from_s) continue;
    ++r.frames;
    for (const auto& tr : m.tracks) ids.insert(tr.id);
    for (size_t i = 0; i < truth.size(); ++i) {
      const double az = truth[i].azimuth(t);
      double nearest = 1e9;
      for (const auto& tr : m.tracks) nearest = std::min(nearest, angular_distance(tr.azimuth, az));
      auto& s = r.sources[i];
      if (nearest <= req.detect_deg) s.seconds_tracked += r.frame_period_s;
      if (!truth[i].active(t)) continue;
      ++s.active_frames;
      if (nearest <= req.detect_deg) ++s.detected_frames;
      if (!m.tracks.empty()) errors[i].push_back(nearest);
    }
  }
  r.distinct_track_ids = static_cast<int>(ids.size());
  for (size_t i = 0; i < truth.size(); ++i) {
    auto& s = r.sources[i];
    s.error_frames = static_cast<int>(errors[i].size());
    double sum = 0.0;
    for (double e : errors[i]) sum += e;
    s.mean_error = errors[i].empty() ? 0.0 : sum / static_cast<double>(errors[i].size());
    s.median_error = percentile(errors[i], 0.5);
    s.p90_error = percentile(errors[i], 0.9);
  }
  return r;
}

}  // namespace masa::test
