// masa metrics --ref R.wav --deg D.wav [--json]: STOI, ESTOI, SDR, SI-SDR and PESQ of one pair.
#include <cstdio>
#include <iostream>

#include "command_registry.hpp"
#include "masa/audio_io/wav_file.hpp"
#include "masa/evaluation/metric_report.hpp"
#include "masa/evaluation/segmented_scoring.hpp"
#include "masa/metrics/stoi.hpp"
#include "masa/runtime/agent.hpp"

namespace {

namespace fs = std::filesystem;
using masa::rt::ConfigError;

// The header of a mono file, or ConfigError naming it.
masa::audio_io::AudioInfo mono_info(const fs::path& path, const char* role) {
  const auto info = masa::audio_io::read_audio_info(path);
  if (info.channels != 1)
    throw ConfigError(path.string() + ": has " + std::to_string(info.channels) + " channels; masa metrics compares mono files (extract the " +
                      role + " channel first)");
  return info;
}

// Reads the whole signal once in blocks (checking every sample as it goes); returns its length
// at `rate`. ConfigError when every sample is zero.
int64_t checked_length(const fs::path& path, int rate, const std::string& role) {
  masa::evaluation::MonoSignalReader in(path, rate, role);
  std::vector<float> block(8192);
  int64_t n = 0;
  bool silent = true;
  for (size_t got; (got = in.read(block)) > 0; n += static_cast<int64_t>(got))
    for (size_t i = 0; i < got; ++i) silent = silent && block[i] == 0.0f;
  if (silent) throw ConfigError(path.string() + ": the " + role + " is silent (every sample is zero)");
  return n;
}

std::function<int()> add_metrics(CLI::App& app) {
  struct Options {
    fs::path ref, deg;
    bool json = false, no_pesq = false;
    double segment_s = masa::evaluation::kDefaultScoringSegmentS;
  };
  auto o = std::make_shared<Options>();
  app.add_option("-r,--ref", o->ref, "clean reference WAV (mono)")->required();
  app.add_option("-d,--deg", o->deg, "degraded / processed WAV (mono)")->required();
  app.add_flag("--json", o->json, "print the metrics as JSON");
  app.add_flag("--no-pesq", o->no_pesq, "skip PESQ");
  app.add_option("--segment", o->segment_s,
                 "score files longer than this many seconds in equal segments and report their length-weighted means "
                 "(memory stays flat on long files; 0: always in one piece)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.footer(
      "STOI and ESTOI as pystoi 0.4 computes them, BSS-eval v3 SDR (512-tap filter, as mir_eval), SI-SDR (zero-mean), and "
      "PESQ (ITU-T P.862.2 wideband MOS-LQO at 16 kHz, P.862.1 narrowband at 8 kHz; the narrowband scores in the JSON "
      "too; MASA_PESQ=off skips it; MASA_PESQ_CROSS_CHECK=auto|python|command adds an external backend's value beside "
      "it). A degraded file at another rate is resampled to the reference's rate; "
      "files of different lengths are trimmed to the shorter, with a notice on stderr. Both files are read in blocks; "
      "longer than --segment they are scored in equal segments (the segments in the JSON).");
  return [o] {
    const auto ref = mono_info(o->ref, "reference");
    const auto deg = mono_info(o->deg, "degraded");
    const int rate = ref.sample_rate;
    std::vector<std::string> notices;
    // Checked first in one streaming pass each (finite, not silent, their lengths), then scored
    // block by block in segments: memory does not grow with the files.
    const int64_t nr = checked_length(o->ref, rate, "reference signal");
    const int64_t nd = checked_length(o->deg, rate, "degraded signal");
    if (deg.sample_rate != rate)
      notices.push_back(o->deg.string() + ": sample rate " + std::to_string(deg.sample_rate) + " Hz differs from the reference's " +
                        std::to_string(rate) + " Hz; resampled to " + std::to_string(rate) + " Hz");
    const int64_t n = std::min(nr, nd);
    if (nr != nd)
      notices.push_back("lengths differ (reference " + std::to_string(nr) + " samples, degraded " + std::to_string(nd) +
                        " samples at " + std::to_string(rate) + " Hz); both trimmed to the first " + std::to_string(n));
    masa::evaluation::SegmentedMetrics scored;
    try {
      masa::evaluation::MonoSignalReader r(o->ref, rate, "reference signal"), d(o->deg, rate, "degraded signal");
      scored = masa::evaluation::score_in_segments(r, d, n, rate, !o->no_pesq, o->segment_s);
    } catch (const masa::metrics::MetricError& e) {
      throw ConfigError(o->ref.string() + " / " + o->deg.string() + ": " + e.what());
    }
    notices.insert(notices.end(), scored.notices.begin(), scored.notices.end());
    for (const auto& m : notices) std::fprintf(stderr, "notice: %s\n", m.c_str());
    const masa::evaluation::MetricValues& v = scored.overall;
    if (o->json) {
      nlohmann::json j = masa::evaluation::metrics_json(v);
      j["ref"] = o->ref.string();
      j["deg"] = o->deg.string();
      j["sample_rate"] = rate;
      j["samples"] = n;
      if (scored.segments.size() > 1) j["segments"] = masa::evaluation::segments_json(scored.segments);
      j["notices"] = notices;
      std::cout << j.dump(2) << "\n";
    } else {
      using masa::evaluation::format_value;
      std::printf("reference  %s\ndegraded   %s\n%lld samples at %d Hz (%.3f s)\n", o->ref.string().c_str(), o->deg.string().c_str(),
                  static_cast<long long>(n), rate, static_cast<double>(n) / rate);
      std::printf("STOI       %s%s\n", format_value(v.stoi, 4).c_str(), v.stoi_too_short ? "  (too short: pystoi's placeholder)" : "");
      std::printf("ESTOI      %s\n", format_value(v.estoi, 4).c_str());
      std::printf("SDR        %s dB\n", format_value(v.sdr_db, 2).c_str());
      std::printf("SI-SDR     %s dB\n", format_value(v.si_sdr_db, 2).c_str());
      if (v.pesq.available) {
        std::printf("PESQ       %.3f  (MOS-LQO, %s, %s; narrowband %.3f, raw %.3f)\n", v.pesq.mos_lqo, v.pesq.mode.c_str(),
                    v.pesq.backend.c_str(), v.pesq_nb, v.pesq_nb_raw);
        if (v.pesq_cross_check)
          std::printf("PESQ check %s\n", v.pesq_cross_check->available
                                              ? (masa::evaluation::format_value(v.pesq_cross_check->mos_lqo, 3) + " (" +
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
