// masa record --port P… --out FILE.wav: writes JACK ports to a float WAV (48 kHz, one channel
// per port) until SIGINT/SIGTERM or --duration.
#include <csignal>
#include <ctime>

#include <spdlog/spdlog.h>

#include "command_registry.hpp"
#include "live_host.hpp"
#include "masa/live/jack_session.hpp"

namespace {

namespace rt = masa::rt;

struct RecordRequest {
  std::vector<std::string> ports;
  std::string match, out, client = "masa_record";
  double duration = 0;
};

std::function<int()> add_record(CLI::App& app) {
  auto r = std::make_shared<RecordRequest>();
  app.add_option("--port", r->ports, "JACK output port to record, e.g. system:capture_1 (repeatable; one channel each)");
  app.add_option("--match", r->match, "record every JACK output port matching this regex (in JACK's order)");
  app.add_option("-o,--out", r->out, "WAV file to write (float32, 48 kHz)")->required();
  app.add_option("--duration", r->duration, "seconds to record (default: until SIGINT/SIGTERM)")->check(CLI::NonNegativeNumber);
  app.add_option("--client", r->client, "JACK client name");
  return [r] {
    masa::cli::block_stop_signals();
    std::vector<std::string> ports = r->ports;
    if (!r->match.empty()) {
      jack_client_t* probe = masa::live::open_jack_client(r->client + "_probe");
      const auto found = masa::live::jack_find_ports(probe, r->match, JackPortIsOutput);
      jack_client_close(probe);
      if (found.empty()) throw rt::ConfigError("--match '" + r->match + "': no JACK output port matches");
      ports.insert(ports.end(), found.begin(), found.end());
    }
    if (ports.empty()) throw rt::ConfigError("nothing to record: give --port PORT or --match REGEX");
    masa::live::PortRecorder rec(r->client, ports, r->out);
    rec.start();
    std::printf("%s{\"name\":\"record\",\"ports\":%zu}\n", masa::cli::kReadyPrefix, ports.size());
    std::fflush(stdout);
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    double left = r->duration > 0 ? r->duration : 1e300;
    while (left > 0 && !rec.server_gone()) {
      const double step = std::min(0.1, left);
      timespec ts{0, static_cast<long>(step * 1e9)};
      if (sigtimedwait(&set, nullptr, &ts) > 0) break;
      left -= step;
    }
    rec.stop();
    if (rec.server_gone()) {
      spdlog::error("the JACK server stopped: recorded {:.2f} s to {} before it did",
                    static_cast<double>(rec.frames_written()) / rt::kSampleRate, r->out);
      return masa::cli::kExitBadInput;
    }
    spdlog::info("recorded {:.2f} s from {} port(s) to {} ({} periods dropped, {} xruns)",
                 static_cast<double>(rec.frames_written()) / rt::kSampleRate, ports.size(), r->out, rec.dropped_periods(), rec.xruns());
    return masa::cli::kExitOk;
  };
}

}  // namespace

MASA_REGISTER_COMMAND("record", "record JACK ports to a WAV file", add_record)
