// masa metrics --ref R.wav --deg D.wav [--json]: STOI, ESTOI, SDR, SI-SDR and PESQ of one pair.
#include <cstdio>
#include <iostream>

#include "command_registry.hpp"
#include "masa/audio_io/wav_file.hpp"
#include "masa/dsp/resampler.hpp"
#include "masa/metrics/stoi.hpp"
#include "masa/runtime/agent.hpp"
#include "metric_report.hpp"

namespace {

namespace fs = std::filesystem;
using masa::rt::ConfigError;

// A mono, finite, non-silent file, or ConfigError naming it.
masa::audio_io::AudioData load_mono(const fs::path& path, const char* role) {
  masa::audio_io::AudioData a = masa::audio_io::read_audio(path);
  if (a.channels != 1)
    throw ConfigError(path.string() + ": has " + std::to_string(a.channels) + " channels; masa metrics compares mono files (extract the " +
                      role + " channel first)");
  if (const int64_t bad = masa::audio_io::first_non_finite(a.samples); bad >= 0)
    throw ConfigError(path.string() + ": sample " + std::to_string(bad) + " is " + (std::isnan(a.samples[static_cast<size_t>(bad)]) ? "NaN" : "infinite") +
                      "; the " + role + " signal must be finite");
  bool silent = true;
  for (float v : a.samples) silent = silent && v == 0.0f;
  if (silent) throw ConfigError(path.string() + ": the " + std::string(role) + " signal is silent (every sample is zero)");
  return a;
}

std::function<int()> add_metrics(CLI::App& app) {
  struct Options {
    fs::path ref, deg;
    bool json = false, no_pesq = false;
  };
  auto o = std::make_shared<Options>();
  app.add_option("-r,--ref", o->ref, "clean reference WAV (mono)")->required();
  app.add_option("-d,--deg", o->deg, "degraded / processed WAV (mono)")->required();
  app.add_flag("--json", o->json, "print the metrics as JSON");
  app.add_flag("--no-pesq", o->no_pesq, "skip PESQ");
  app.footer(
      "STOI and ESTOI as pystoi 0.4 computes them, BSS-eval v3 SDR (512-tap filter, as mir_eval), SI-SDR (zero-mean), and "
      "PESQ (ITU-T P.862.2 wideband MOS-LQO at 16 kHz, P.862.1 narrowband at 8 kHz; the narrowband scores in the JSON "
      "too; MASA_PESQ=off skips it; MASA_PESQ_CROSS_CHECK=auto|python|command adds an external backend's value beside "
      "it). A degraded file at another rate is resampled to the reference's rate; "
      "files of different lengths are trimmed to the shorter, with a notice on stderr.");
  return [o] {
    const auto ref = load_mono(o->ref, "reference");
    auto deg = load_mono(o->deg, "degraded");
    std::vector<std::string> notices;
    std::vector<float> r = ref.samples, d = deg.samples;
    if (deg.sample_rate != ref.sample_rate) {
      notices.push_back(o->deg.string() + ": sample rate " + std::to_string(deg.sample_rate) + " Hz differs from the reference's " +
                        std::to_string(ref.sample_rate) + " Hz; resampled to " + std::to_string(ref.sample_rate) + " Hz");
      d = masa::dsp::resample(d, deg.sample_rate, ref.sample_rate);
    }
    if (r.size() != d.size()) {
      const size_t n = std::min(r.size(), d.size());
      notices.push_back("lengths differ (reference " + std::to_string(r.size()) + " samples, degraded " + std::to_string(d.size()) +
                        " samples at " + std::to_string(ref.sample_rate) + " Hz); both trimmed to the first " + std::to_string(n));
      r.resize(n);
      d.resize(n);
    }
    for (const auto& n : notices) std::fprintf(stderr, "notice: %s\n", n.c_str());
    masa::cli::MetricValues v;
    try {
      v = masa::cli::compute_metrics(r, d, ref.sample_rate, !o->no_pesq);
    } catch (const masa::metrics::MetricError& e) {
      throw ConfigError(o->ref.string() + " / " + o->deg.string() + ": " + e.what());
    }
    if (o->json) {
      nlohmann::json j = masa::cli::metrics_json(v);
      j["ref"] = o->ref.string();
      j["deg"] = o->deg.string();
      j["sample_rate"] = ref.sample_rate;
      j["samples"] = r.size();
      j["notices"] = notices;
      std::cout << j.dump(2) << "\n";
    } else {
      using masa::cli::format_value;
      std::printf("reference  %s\ndegraded   %s\n%zu samples at %d Hz (%.3f s)\n", o->ref.string().c_str(), o->deg.string().c_str(),
                  r.size(), ref.sample_rate, static_cast<double>(r.size()) / ref.sample_rate);
      std::printf("STOI       %s%s\n", format_value(v.stoi, 4).c_str(), v.stoi_too_short ? "  (too short: pystoi's placeholder)" : "");
      std::printf("ESTOI      %s\n", format_value(v.estoi, 4).c_str());
      std::printf("SDR        %s dB\n", format_value(v.sdr_db, 2).c_str());
      std::printf("SI-SDR     %s dB\n", format_value(v.si_sdr_db, 2).c_str());
      if (v.pesq.available) {
        std::printf("PESQ       %.3f  (MOS-LQO, %s, %s; narrowband %.3f, raw %.3f)\n", v.pesq.mos_lqo, v.pesq.mode.c_str(),
                    v.pesq.backend.c_str(), v.pesq_nb, v.pesq_nb_raw);
        if (v.pesq_cross_check)
          std::printf("PESQ check %s\n", v.pesq_cross_check->available
                                              ? (masa::cli::format_value(v.pesq_cross_check->mos_lqo, 3) + " (" +
                                                 v.pesq_cross_check->backend + ")").c_str()
                                              : ("unavailable: " + v.pesq_cross_check->reason).c_str());
      } else {
        std::printf("PESQ       unavailable: %s\n", v.pesq.reason.c_str());
      }
    }
    return masa::cli::kExitOk;
  };
}

}  // namespace

MASA_REGISTER_COMMAND("metrics", "speech metrics of a processed file against its reference (STOI, ESTOI, SDR, SI-SDR, PESQ)",
                      add_metrics)
