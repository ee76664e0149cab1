#pragma once
// Speech metrics of recordings of any length. STOI, BSS-eval and PESQ take whole signals; a
// 1-hour score would hold every 16-kHz signal it compares. Here both signals are read in blocks
// (rt::OfflineInput: checked and converted as they are read) and scored in segments of at most
// `segment_s` seconds; the reported values are the segments' means weighted by their length.
// A window no longer than one segment is scored in one piece, exactly as before.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "masa/evaluation/metric_report.hpp"
#include "masa/runtime/offline_input.hpp"

namespace masa::evaluation {

// Two minutes: every scene of docs/results is scored in one piece (none is longer), and the
// metrics' working memory stays near 200 MB (BSS-eval, STOI and PESQ take about 1.7 MB per second
// of the piece they score).
constexpr double kDefaultScoringSegmentS = 120.0;

// One mono file read in consecutive ranges at `rate` (converted when the file has another).
// Throws ConfigError for a file that is not mono, audio_io::AudioFileError for one that is
// unreadable or holds a NaN/Inf ("the <role> must be finite"; callers with a better message for
// the channel count check the header first).
class MonoSignalReader {
 public:
  MonoSignalReader(const std::filesystem::path& path, int rate, const std::string& role);
  int64_t frames() const { return input_.frames(); }  // at `rate`
  int source_rate() const { return input_.source_rate(); }
  // Fills `out` (fewer only at the end of the file); returns how many.
  size_t read(std::span<float> out);
  void skip(int64_t n);
  const std::filesystem::path& path() const { return input_.path(); }
  const std::string& role() const { return role_; }

 private:
  bool refill();  // the next block into block_; false at the end

  std::string role_;
  rt::OfflineInput input_;
  std::vector<float> block_;
  size_t at_ = 0, have_ = 0;
};

struct ScoringSegment {
  double t0_s = 0, t1_s = 0;  // in the reference's time
  MetricValues values;
  bool scored = true;  // false: the reference is silent there (skipped)
};

struct SegmentedMetrics {
  MetricValues overall;  // length-weighted means over the scored segments
  std::vector<ScoringSegment> segments;
  std::vector<std::string> notices;
};

// Scores the next `n` samples of `ref` against the next `n` of `deg` (both at `rate`), in
// ceil(n / segment) segments of equal length (segment_s 0: one piece). A segment whose degraded
// signal is silent has SDR and SI-SDR −inf (it is undefined there); one whose reference is silent
// is skipped with a notice. `t0_s` is the reference time of the first sample (for the segments'
// times). Throws ConfigError when the reference is silent everywhere.
SegmentedMetrics score_in_segments(MonoSignalReader& ref, MonoSignalReader& deg, int64_t n, int rate, bool with_pesq,
                                   double segment_s, double t0_s = 0);

// The first `segment_s` seconds of each file (whole files when shorter): what the content delay
// between them is estimated on (metrics::estimate_delay, up to max_delay samples).
int64_t estimate_file_delay(const std::filesystem::path& ref, const std::filesystem::path& deg, int rate, int64_t max_delay,
                            double segment_s);

// JSON of the segments (only written when there is more than one).
nlohmann::json segments_json(const std::vector<ScoringSegment>& segments);

}  // namespace masa::evaluation
