#include "masa/offline/offline_run.hpp"

#include <openssl/evp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <spdlog/spdlog.h>

#include "masa/runtime/array_config.hpp"
#include "masa/runtime/graph.hpp"
#include "masa/runtime/offline_executor.hpp"
#include "masa/runtime/offline_input.hpp"
#include "masa/runtime/run_recorder.hpp"
#include "masa/runtime/set_config.hpp"
#include "masa/runtime/topic_type.hpp"
#include "masa/scenes/temp_dirs.hpp"

namespace masa::offline {

namespace fs = std::filesystem;

std::string sha256_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw audio_io::AudioFileError(path.string() + ": cannot read");
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr);
  std::vector<char> buf(1 << 16);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    if (in.gcount() > 0) EVP_DigestUpdate(ctx, buf.data(), static_cast<size_t>(in.gcount()));
  }
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_DigestFinal_ex(ctx, md, &len);
  EVP_MD_CTX_free(ctx);
  std::string hex;
  char b[3];
  for (unsigned int i = 0; i < len; ++i) {
    std::snprintf(b, sizeof b, "%02x", md[i]);
    hex += b;
  }
  return hex;
}

audio_io::AudioData load_input(const fs::path& path, const std::function<void(const std::string&)>& notice) {
  return rt::read_offline_input(path, notice);
}

namespace {

nlohmann::json resolved_set(const rt::Graph& g) {
  nlohmann::json j;
  j["name"] = g.set_name;
  if (g.array) {
    j["array"]["name"] = g.array->name;
    j["array"]["speed_of_sound"] = g.array->speed_of_sound;
    for (const auto& m : g.array->mics) j["array"]["mics"].push_back({m.x, m.y, m.z});
  }
  for (const auto& h : g.agents) {
    nlohmann::json a{{"name", h->name()}, {"type", h->type()}, {"latency_samples", h->agent().latency_samples()}};
    a["params"] = nlohmann::json::object();
    for (const auto& p : h->declaration().params()) a["params"][p.name()] = p.value_text();
    j["agents"].push_back(a);
  }
  for (const auto& q : g.topics) {
    nlohmann::json t{{"name", q->name()}, {"type", q->type().ros_type}, {"latency_s", q->settings().latency_s},
                     {"depth", q->settings().depth}, {"published", q->published()}, {"dropped", q->dropped()}};
    for (const auto* p : q->publishers()) t["publishers"].push_back(p->name());
    for (const auto& s : q->subscribers()) t["subscribers"].push_back(s.host->name());
    j["topics"].push_back(t);
  }
  return j;
}

// This process's peak resident memory in MB (Linux: VmHWM, which counts this program's image
// only, unlike getrusage's maxrss after an exec); NaN where /proc is not there.
double peak_resident_mb() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return std::nan("");
}

nlohmann::json statistics(const rt::Graph& g) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& h : g.agents) {
    const auto& s = h->stats();
    nlohmann::json a{{"process_calls", s.process_calls},
                     {"process_mean_us", s.mean_process_seconds() * 1e6},
                     {"process_max_us", s.process_seconds_max * 1e6},
                     {"process_total_s", s.process_seconds_total},
                     {"callbacks_total_s", s.callback_seconds_total},
                     {"messages_received", s.messages_received},
                     {"messages_published", s.messages_published},
                     {"messages_dropped", s.messages_dropped},
                     {"messages_late", s.messages_late},
                     {"timer_fires", s.timer_fires}};
    for (const auto& c : h->declaration().counters()) a["counters"][c.name()] = c.value();
    for (const auto& w : h->declaration().warnings()) a["warnings"][w.name()] = w.count();
    j[h->name()] = a;
  }
  return j;
}

}  // namespace

std::vector<MissingModelFile> missing_model_files(const std::string& set_name, const std::vector<std::string>& overrides,
                                                  const fs::path& data_dir_in) {
  const fs::path data_dir = data_dir_in.empty() ? rt::default_data_dir() : data_dir_in;
  const rt::SetConfig set = rt::load_set(set_name, data_dir);
  rt::GraphOptions gopt;
  gopt.data_dir = data_dir;
  for (const auto& o : overrides) gopt.overrides.push_back(rt::parse_override(o));
  // Audio edges from `input` need a channel count: the one the set's array will check for.
  gopt.input_channels = set.array.empty() ? 1 : rt::load_array(set.array, data_dir).mic_count();
  const rt::Graph graph = rt::build_graph(set, gopt);
  std::vector<MissingModelFile> out;
  for (const auto& h : graph.agents) {
    for (const auto& p : h->declaration().params()) {
      if (p.name() != "model") continue;
      const fs::path file(p.value_text());
      const fs::path resolved = file.is_absolute() ? file : data_dir / file;
      std::error_code ec;
      if (!fs::exists(resolved, ec)) out.push_back({h->name(), h->type(), resolved});
    }
  }
  return out;
}

nlohmann::json run_offline(const OfflineRunRequest& req) {
  const fs::path data_dir = req.data_dir.empty() ? rt::default_data_dir() : req.data_dir;
  const rt::SetConfig set = rt::load_set(req.set, data_dir);
  rt::GraphOptions gopt;
  gopt.data_dir = data_dir;
  for (const auto& o : req.overrides) gopt.overrides.push_back(rt::parse_override(o));
  scenes::check_destination(req.out, req.overwrite);
  scenes::check_destination_spares(req.out, req.input, "input");

  // Read as it runs: memory does not grow with the recording (checked and converted block by block).
  rt::OfflineInput input(req.input, [](const std::string& s) { spdlog::warn("{}", s); });
  gopt.input_channels = input.channels();
  rt::Graph graph = rt::build_graph(set, gopt);
  for (const auto& n : graph.notices) spdlog::info("{}", n);

  scenes::TempDirBeside tmp(req.out);
  const auto wall0 = std::chrono::steady_clock::now();
  rt::OfflineExecutor exec(graph, [](const std::string& s) { spdlog::warn("{}", s); });
  rt::RunRecorder recorder(tmp.path(), graph);
  // The recorder, plus the request's own tap when it has one.
  struct Tap : rt::OfflineObserver {
    rt::RunRecorder* recorder;
    const OfflineRunRequest* req;
    void on_published(const rt::TopicQueue& q, const void* m, const rt::TopicQueue::Entry& e) override {
      recorder->on_published(q, m, e);
      if (req->on_message) req->on_message(q.name(), e.published.seconds(), q.type().to_json(m));
    }
    void on_block_done(const rt::Graph& g, const rt::Block& b) override { recorder->on_block_done(g, b); }
  } tap;
  tap.recorder = &recorder;
  tap.req = &req;
  exec.set_observer(&tap);
  rt::ConfigureContext ctx;
  ctx.data_dir = data_dir;
  ctx.info = [](const std::string& s) { spdlog::info("{}", s); };
  ctx.warn = [](const std::string& s) { spdlog::warn("{}", s); };
  exec.start(ctx);

  const double seconds = static_cast<double>(input.frames()) / rt::kSampleRate;
  // Progress every 10%, once a run has taken more than two seconds.
  int last_pct = -1;
  exec.run(input, [&](double f) {
    const int pct = static_cast<int>(f * 100);
    const bool show = req.progress && std::chrono::steady_clock::now() - wall0 > std::chrono::seconds(2);
    if (show && pct / 10 != last_pct / 10) {
      std::fprintf(stderr, "  %s: %3d%% of %.1f s\n", set.name.c_str(), pct, seconds);
      last_pct = pct;
    }
  });
  exec.stop();
  recorder.close();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  nlohmann::json manifest;
  manifest["masa_version"] = MASA_VERSION;
  manifest["git_hash"] = MASA_GIT_HASH;
  manifest["executor"] = "offline";
  manifest["input"] = {{"path", fs::absolute(req.input).string()},
                       {"sha256", sha256_file(req.input)},
                       {"channels", input.channels()},
                       {"sample_rate", rt::kSampleRate},
                       {"frames", input.frames()},
                       {"seconds", seconds}};
  manifest["set"] = resolved_set(graph);
  manifest["set"]["source"] = set.source.string();
  manifest["overrides"] = req.overrides;
  manifest["statistics"] = statistics(graph);
  manifest["blocks"] = exec.blocks_done();
  manifest["wall_seconds"] = wall;
  if (const double rss = peak_resident_mb(); std::isfinite(rss)) manifest["peak_rss_mb"] = rss;
  manifest["real_time_factor"] = seconds > 0 ? wall / seconds : 0.0;  // < 1 is faster than real time
  {
    std::ofstream m(tmp.path() / "manifest.json");
    m << manifest.dump(2) << "\n";
    if (!m) throw rt::ConfigError((tmp.path() / "manifest.json").string() + ": cannot write");
  }
  tmp.commit(req.out, req.overwrite);
  return manifest;
}

}  // namespace masa::offline
