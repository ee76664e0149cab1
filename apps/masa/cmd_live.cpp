// masa live SET: a whole set in one process under the live executor (JACK-driven, one worker
// thread per agent). Topics stay in the process; --dds also publishes them on DDS (ROS 2 names)
// and takes topics that no agent of the set publishes from DDS.
#include <spdlog/spdlog.h>

#include "command_registry.hpp"
#include "live_host.hpp"
#include "masa/dds/live_transport.hpp"
#include "stats_publisher.hpp"
#include "masa/live/jack_session.hpp"
#include "masa/runtime/array_config.hpp"
#include "masa/runtime/graph.hpp"

namespace {

namespace rt = masa::rt;

struct LiveRequest {
  std::string set, capture, client = "masa";
  std::vector<std::string> overrides;
  bool no_jack = false, dds = false, json = false;
  double duration = 0, status_interval = 0;
};

std::function<int()> add_live(CLI::App& app) {
  auto r = std::make_shared<LiveRequest>();
  app.add_option("set", r->set, "agent set: a name from configs/sets/ or a YAML path")->required();
  app.add_option("--set", r->overrides, "override a parameter: AGENT.PARAM=VALUE (repeatable)");
  app.add_option("--capture", r->capture, "connect input_k to the k-th JACK port matching: 'physical' or a regex");
  app.add_option("--client", r->client, "JACK client name");
  app.add_flag("--no-jack", r->no_jack, "no JACK: periods from the system clock, silent input");
  app.add_flag("--dds", r->dds, "also exchange topics over DDS (ROS 2 names, ROS_DOMAIN_ID)");
  app.add_option("--duration", r->duration, "stop after this many seconds")->check(CLI::NonNegativeNumber);
  app.add_option("--status-interval", r->status_interval, "log statistics this often (s)")->check(CLI::NonNegativeNumber);
  app.add_flag("--json", r->json, "print the statistics as JSON when stopping");
  return [r] {
    masa::cli::block_stop_signals();
    const auto data_dir = rt::default_data_dir();
    const rt::SetConfig set = rt::load_set(r->set, data_dir);
    rt::GraphOptions gopt;
    gopt.data_dir = data_dir;
    for (const auto& o : r->overrides) gopt.overrides.push_back(rt::parse_override(o));
    gopt.input_channels = set.array.empty() ? 1 : rt::load_array(set.array, data_dir).mic_count();
    rt::Graph graph = rt::build_graph(set, gopt);
    for (const auto& n : graph.notices) spdlog::info("{}", n);
    std::unique_ptr<masa::dds::LiveDdsTransport> dds;
    if (r->dds) {
      try {
        dds = std::make_unique<masa::dds::LiveDdsTransport>();
      } catch (const std::runtime_error& e) {
        throw rt::ConfigError(e.what());
      }
    }
    masa::live::LiveOptions lopt;
    lopt.client_name = r->client;
    lopt.use_jack = !r->no_jack;
    lopt.transport = dds.get();
    masa::live::LiveExecutor exec(graph, lopt);
    rt::ConfigureContext ctx;
    ctx.data_dir = data_dir;
    ctx.info = [](const std::string& s) { spdlog::info("{}", s); };
    ctx.warn = [](const std::string& s) { spdlog::warn("{}", s); };
    masa::cli::LiveHostOptions hopt;
    hopt.name = set.name;
    hopt.duration_s = r->duration;
    hopt.json = r->json;
    hopt.status_interval_s = r->status_interval;
    if (dds) {
      hopt.transport_stats = [&dds] { return dds->dds().statistics(); };
      hopt.publish_stats = masa::cli::stats_publisher(dds->dds());
    }
    if (!r->capture.empty() && !r->no_jack) {
      jack_client_t* probe = masa::live::open_jack_client(r->client + "_probe");
      hopt.connect_inputs = masa::live::jack_find_ports(probe, r->capture == "physical" ? "" : r->capture,
                                                       JackPortIsOutput | (r->capture == "physical" ? JackPortIsPhysical : 0));
      jack_client_close(probe);
    }
    return masa::cli::run_live(exec, ctx, hopt);
  };
}

}  // namespace

MASA_REGISTER_COMMAND("live", "run a set in one process with the live executor (JACK)", add_live)
