// Run directories (`masa run --out`): the input is one topic log (JSON lines), written as each
// topic file `masa report` and `masa dashboard --run` read, beside a valid manifest; both
// readers must refuse what is malformed with rt::ConfigError or skip it, never crash.
#include <fstream>

#include "masa/dashboard/dashboard_server.hpp"
#include "fuzz_input.hpp"
#include "masa/report/run_report.hpp"
#include "masa/runtime/agent.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto run = masa::fuzz::scratch_dir() / "run";
  std::filesystem::create_directories(run / "topics");
  std::ofstream(run / "manifest.json") << R"({"set": {"name": "Fuzz"}, "input": {"seconds": 10.0}})";
  for (const char* topic : {"theta_est", "theta", "masa_tracks", "STOI", "SDR", "doafrequencies", "masa_levels"}) {
    std::ofstream f(run / "topics" / (std::string(topic) + ".jsonl"), std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    masa::report::ReportRequest r;
    r.run_dir = run;
    r.png = false;
    (void)masa::report::write_report(r);
  } catch (const masa::rt::ConfigError&) {
  }
  masa::dashboard::EventHub hub(1000);
  try {
    masa::dashboard::replay_run(run, hub, 0.0, std::nullopt);
  } catch (const masa::rt::ConfigError&) {
  }
  return 0;
}
