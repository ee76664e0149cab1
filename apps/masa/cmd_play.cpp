// masa play FILE.wav: feeds a multichannel file into JACK in real time (the paper's evaluation
// method), one output port out_1..out_C per channel. Other rates are resampled to 48 kHz first.
#include <csignal>
#include <cstdio>
#include <ctime>
#include <iostream>

#include <unistd.h>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "command_registry.hpp"
#include "live_host.hpp"
#include "masa/live/jack_session.hpp"
#include "masa/offline/offline_run.hpp"

namespace {

namespace rt = masa::rt;

struct PlayRequest {
  std::string file, client = "masa_play";
  std::vector<std::string> connect;
  bool loop = false;
};

bool stop_signal_within(double seconds) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  timespec ts{0, static_cast<long>(seconds * 1e9)};
  return sigtimedwait(&set, nullptr, &ts) > 0;
}

std::function<int()> add_play(CLI::App& app) {
  auto r = std::make_shared<PlayRequest>();
  app.add_option("file", r->file, "audio file, one channel per mic (48 kHz; other rates are resampled)")->required();
  app.add_option("--connect", r->connect,
                 "JACK port regex: out_k is connected to the k-th matching input port (repeatable, e.g. 'soundloc:input_')");
  app.add_option("--client", r->client, "JACK client name");
  app.add_flag("--loop", r->loop, "start again at the end (until SIGINT/SIGTERM)");
  app.footer("Prints `MASA_READY {json}` once its ports exist; exits 0 when the file has been played, 1 if the JACK "
             "server stops first.");
  return [r] {
    masa::cli::block_stop_signals();
    auto audio = masa::offline::load_input(r->file, [](const std::string& s) { spdlog::warn("{}", s); });
    const double seconds = static_cast<double>(audio.frames()) / rt::kSampleRate;
    masa::live::FilePlayer player(r->client, std::move(audio), r->loop);
    player.start();
    jack_client_t* probe = masa::live::open_jack_client(r->client + "_connect");
    for (const auto& pattern : r->connect) {
      const auto targets = masa::live::jack_find_ports(probe, pattern, JackPortIsInput);
      if (targets.empty()) {
        jack_client_close(probe);
        throw rt::ConfigError("--connect '" + pattern + "': no JACK input port matches");
      }
      for (size_t k = 0; k < player.ports().size() && k < targets.size(); ++k) {
        const std::string err = player.connect(player.ports()[k], targets[k]);
        if (!err.empty()) {
          jack_client_close(probe);
          throw rt::ConfigError(err);
        }
      }
    }
    jack_client_close(probe);
    nlohmann::json ready{{"name", "play"}, {"outputs", player.ports()}, {"pid", static_cast<int>(getpid())}, {"seconds", seconds}};
    std::cout << masa::cli::kReadyPrefix << ready.dump() << std::endl;
    bool interrupted = false;
    while (!player.finished() && !player.server_gone()) {
      if (stop_signal_within(0.05)) {
        interrupted = true;
        break;
      }
    }
    if (player.server_gone()) {
      spdlog::error("the JACK server stopped after {:.2f} s of {}; exiting",
                    static_cast<double>(player.frames_played()) / rt::kSampleRate, r->file);
      return masa::cli::kExitBadInput;
    }
    spdlog::info("played {:.2f} s of {}{}, {} xruns", static_cast<double>(player.frames_played()) / rt::kSampleRate, r->file,
                 interrupted ? " (interrupted)" : "", player.xruns());
    return masa::cli::kExitOk;
  };
}

}  // namespace

MASA_REGISTER_COMMAND("play", "feed a multichannel file into JACK in real time", add_play)
