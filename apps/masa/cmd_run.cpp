// masa run SET --input WAV --out DIR [--set agent.param=value]...
#include <cstdio>
#include <iostream>

#include <spdlog/spdlog.h>

#include "command_registry.hpp"
#include "offline_run.hpp"

namespace {

std::function<int()> add_run(CLI::App& app) {
  auto req = std::make_shared<masa::cli::OfflineRunRequest>();
  auto json = std::make_shared<bool>(false);
  app.add_option("set", req->set, "agent set: a name from configs/sets/ or a YAML path")->required();
  app.add_option("-i,--input", req->input, "multichannel WAV, one channel per mic (48 kHz; other rates are resampled)")->required();
  app.add_option("-o,--out", req->out, "result directory (written whole or not at all)")->required();
  app.add_option("--set", req->overrides, "override a parameter: AGENT.PARAM=VALUE (repeatable)");
  app.add_flag("--overwrite", req->overwrite, "replace an existing result directory");
  app.add_flag("--json", *json, "print the manifest as JSON");
  app.footer("Writes DIR/audio/*.wav (every audio output), DIR/topics/*.jsonl (every topic) and DIR/manifest.json.");
  return [=] {
    const auto manifest = masa::cli::run_offline(*req);
    if (*json) {
      std::cout << manifest.dump(2) << "\n";
    } else {
      std::printf("%s: %.1f s of audio in %.2f s (real-time factor %.4f) → %s\n", manifest["set"]["name"].get<std::string>().c_str(),
                  manifest["input"]["seconds"].get<double>(), manifest["wall_seconds"].get<double>(),
                  manifest["real_time_factor"].get<double>(), req->out.string().c_str());
    }
    return masa::cli::kExitOk;
  };
}

}  // namespace

MASA_REGISTER_COMMAND("run", "run an agent set on a recording with the offline executor", add_run)
