// freqselect_scene_eval: soundloc with and without freqselect's masks on a paper-like scene
// (a talker at 0 deg, a car horn interferer, sensor noise), through the offline executor.
// Stand-in for the `paper` scene of `masa sim` until that lands (docs/results/freqselect.md).
//
//   freqselect_scene_eval [--seconds 60] [--horn-az 120] [--sir -6] [--seed 1] [--distance 1.5]
//
// Reports, over the last 30 s: the mean error of the most confident /theta_est direction
// (what doaoptimizer_dummy forwards in the Linear set; held between messages, like /theta), the
// share of /theta_est messages whose most confident direction is the horn, and the share of
// messages that hold any direction on the horn.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "far_field.hpp"
#include "masa/core/angles.hpp"
#include "masa/runtime/graph.hpp"
#include "masa/runtime/offline_executor.hpp"
#include "masa/runtime/set_config.hpp"
#include "masa/speech_corpus/speech_corpus.hpp"
#include "masa/urban_sounds/urban_sounds.hpp"

using namespace masa;
using namespace masa::rt;

namespace {
struct Rec : OfflineObserver {
  std::vector<std::pair<double, msg::DOA>> theta;
  std::vector<std::pair<double, std::string>> classes;
  void on_published(const TopicQueue& q, const void* m, const TopicQueue::Entry& e) override {
    if (q.name() == "/theta_est") theta.emplace_back(e.published.seconds(), *static_cast<const msg::DOA*>(m));
    if (q.name() == "/masa/sound_class") {
      const auto& c = *static_cast<const msg::SoundClass*>(m);
      classes.emplace_back(e.published.seconds(), std::string(c.class_name.begin(), c.class_name.end()));
    }
  }
};

struct Result {
  double mean_err = 0, top_on_horn = 0, any_on_horn = 0;
  size_t messages = 0;
  double horn_share_class = 0;
};

Result run(bool with_freqselect, const std::vector<std::vector<float>>& x, double seconds, double horn_az) {
  std::string yaml = "name: eval\narray: aira3\nagents:\n  - {name: soundloc, params: {max_sources: 3}}\n";
  if (with_freqselect) yaml += "  - {name: freqselect, params: {time_between_predictions: 0.5}}\n";
  yaml += "audio:\n  - {from: input, to: soundloc.mics}\n";
  if (with_freqselect) yaml += "  - {from: \"input[0]\", to: freqselect.mic}\n";
  yaml += "topics:\n  /doafrequencies: {latency: 0.0, depth: 1000}\n";
  GraphOptions o;
  o.data_dir = MASA_SOURCE_DIR;
  o.input_channels = 3;
  Graph g = build_graph(parse_set(yaml, "eval.yaml"), o);
  Rec rec;
  OfflineExecutor exec(g);
  exec.set_observer(&rec);
  ConfigureContext ctx;
  ctx.data_dir = MASA_SOURCE_DIR;
  exec.start(ctx);
  exec.run(x);
  exec.stop();
  Result r;
  const double t0 = seconds - 30.0;
  // Time-weighted error of the held top direction over [t0, seconds].
  double err_int = 0, covered = 0;
  size_t top_horn = 0, any_horn = 0;
  for (size_t i = 0; i < rec.theta.size(); ++i) {
    const auto& [t, m] = rec.theta[i];
    if (m.doas.empty()) continue;
    size_t best = 0;
    for (size_t k = 1; k < m.doas.size(); ++k)
      if (m.confs[k] > m.confs[best]) best = k;
    const double next = i + 1 < rec.theta.size() ? rec.theta[i + 1].first : seconds;
    const double a = std::max(t, t0), b = std::min(next, seconds);
    if (b > a) {
      err_int += angular_distance(m.doas[best], 0.0) * (b - a);
      covered += b - a;
    }
    if (t >= t0) {
      ++r.messages;
      if (angular_distance(m.doas[best], horn_az) < 15.0) ++top_horn;
      bool any = false;
      for (float d : m.doas) any = any || angular_distance(d, horn_az) < 15.0;
      if (any) ++any_horn;
    }
  }
  r.mean_err = covered > 0 ? err_int / covered : NAN;
  r.top_on_horn = r.messages ? static_cast<double>(top_horn) / r.messages : NAN;
  r.any_on_horn = r.messages ? static_cast<double>(any_horn) / r.messages : NAN;
  size_t horn_cls = 0;
  for (const auto& [t, c] : rec.classes) horn_cls += c == "car_horn";
  r.horn_share_class = rec.classes.empty() ? NAN : static_cast<double>(horn_cls) / rec.classes.size();
  return r;
}
}  // namespace

int main(int argc, char** argv) {
  double seconds = 60, horn_az = 120, sir = -6, distance = 1.5;
  uint32_t seed = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    const double v = std::atof(argv[i + 1]);
    if (a == "--seconds") seconds = v;
    else if (a == "--horn-az") horn_az = v;
    else if (a == "--sir") sir = v;
    else if (a == "--seed") seed = static_cast<uint32_t>(v);
    else if (a == "--distance") distance = v;
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  speech::SpeechCorpus corpus;
  const auto talk = corpus.make_stream("ru", seconds, 48000, seed).samples;
  auto horn = urban::synthesize(urban::UrbanClass::car_horn, seconds, 48000, seed + 100).samples;
  // Scale the horn to `sir` dB re the talker (RMS over the whole scene; positive = horn louder).
  double st = 0, sh = 0;
  for (float v : talk) st += static_cast<double>(v) * v;
  for (float v : horn) sh += static_cast<double>(v) * v;
  const double gain = std::sqrt(st / sh) * std::pow(10.0, -sir / 20.0);
  const auto arr = test::aira3();
  std::vector<std::vector<float>> x(arr.mics.size(), std::vector<float>(talk.size(), 0.0f));
  test::add_point_source(x, arr, talk, [](double) { return 0.0; }, distance);
  test::add_point_source(x, arr, horn, [horn_az](double) { return horn_az; }, distance, gain);
  test::add_sensor_noise(x, 0.0005, seed + 7);
  std::printf("scene: %.0f s, ru talker at 0 deg, car horn at %.0f deg, horn %+.1f dB re talker (interference-to-speech), %.1f m, "
              "sensor noise 0.0005 RMS, anechoic\n",
              seconds, horn_az, -sir, distance);
  for (bool fs : {false, true}) {
    const auto r = run(fs, x, seconds, horn_az);
    std::printf("%-22s last 30 s: top-DOA error %.2f deg (time-weighted), top DOA on horn %.1f %%, any DOA on horn %.1f %% "
                "(%zu /theta_est messages)",
                fs ? "soundloc + freqselect" : "soundloc", r.mean_err, 100 * r.top_on_horn, 100 * r.any_on_horn, r.messages);
    if (fs) std::printf(", car_horn predicted in %.1f %% of windows", 100 * r.horn_share_class);
    std::printf("\n");
  }
  return 0;
}
