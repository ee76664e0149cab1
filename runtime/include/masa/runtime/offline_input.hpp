#pragma once
// A recording read block by block for the offline executor (and for scoring), so that memory
// does not depend on its length: checked as it is read (a NaN, an Inf or a sample beyond ±1000 is
// an error naming the sample, the channel and the time), converted to 48 kHz (or another output
// rate) when recorded at another rate, and handed out planar, kBlockFrames frames at a time.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "masa/audio_io/wav_file.hpp"
#include "masa/dsp/resampler.hpp"
#include "masa/runtime/offline_executor.hpp"

namespace masa::rt {

class OfflineInput : public BlockSource {
 public:
  using NoticeFn = std::function<void(const std::string&)>;
  struct Options {
    int output_rate = kSampleRate;
    std::string role = "input";  // names the signal in errors: "the <role> must be finite"
  };
  // Opens the file (throws audio_io::AudioFileError); `notice` hears about a rate conversion.
  explicit OfflineInput(const std::filesystem::path& path, const NoticeFn& notice = {});
  OfflineInput(const std::filesystem::path& path, const Options& options, const NoticeFn& notice = {});

  int channels() const override { return reader_.info().channels; }
  // Frames at the output rate: the file's, or round(frames · output / rate) when converted.
  int64_t frames() const override { return total_; }
  size_t read(std::span<float* const> planar) override;

  int source_rate() const { return reader_.info().sample_rate; }
  const std::filesystem::path& path() const { return path_; }

 private:
  // Fills converted_ with the next interleaved 48-kHz frames; false at the end.
  bool refill();
  void check(const float* interleaved, int64_t frames) const;

  std::filesystem::path path_;
  Options options_;
  audio_io::AudioReader reader_;
  bool convert_ = false;
  dsp::StreamResampler resampler_;
  std::vector<float> raw_, converted_;  // interleaved
  size_t converted_at_ = 0, converted_frames_ = 0;
  int64_t total_ = 0, produced_ = 0;
  bool source_done_ = false;
};

// The whole recording (checked and converted as above) as one interleaved 48-kHz signal: for
// what needs it all at once (a protocol that cuts many runs out of one scene, playback).
audio_io::AudioData read_offline_input(const std::filesystem::path& path, const OfflineInput::NoticeFn& notice = {});

}  // namespace masa::rt
