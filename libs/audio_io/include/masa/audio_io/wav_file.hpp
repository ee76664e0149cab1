#pragma once
// Audio files through libsndfile. Samples are float32 in [-1, 1], interleaved by frame.
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace masa::audio_io {

struct AudioFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct AudioData {
  int sample_rate = 0;
  int channels = 0;
  std::vector<float> samples;  // interleaved, frames * channels

  int64_t frames() const { return channels > 0 ? static_cast<int64_t>(samples.size()) / channels : 0; }
  float at(int64_t frame, int channel) const { return samples[static_cast<size_t>(frame * channels + channel)]; }
  // One channel as its own vector.
  std::vector<float> channel(int c) const;
};

// Reads a whole file. Throws AudioFileError naming the file when it is missing, unreadable,
// not audio, or empty.
AudioData read_audio(const std::filesystem::path& path);

// Header only: rate, channels, frames (no samples read).
struct AudioInfo {
  int sample_rate = 0;
  int channels = 0;
  int64_t frames = 0;
};
AudioInfo read_audio_info(const std::filesystem::path& path);

// Streams frames out of an audio file (any format libsndfile reads), so a recording of any
// length is read in blocks. Throws AudioFileError as read_audio does.
class AudioReader {
 public:
  explicit AudioReader(const std::filesystem::path& path);
  ~AudioReader();
  AudioReader(const AudioReader&) = delete;
  AudioReader& operator=(const AudioReader&) = delete;
  const AudioInfo& info() const { return info_; }
  // Reads up to `frames` frames into `interleaved` (frames × channels floats); returns how many
  // (0 at the end). Throws when the file ends before the frames its header promised.
  int64_t read(float* interleaved, int64_t frames);
  int64_t frames_read() const { return frames_read_; }
  const std::string& path() const { return path_; }

 private:
  void* file_ = nullptr;  // SNDFILE*
  std::string path_;
  AudioInfo info_;
  int64_t frames_read_ = 0;
};

// Writes a 32-bit float WAV. Throws AudioFileError on failure.
void write_wav(const std::filesystem::path& path, const AudioData& audio);
void write_wav_mono(const std::filesystem::path& path, int sample_rate, const std::vector<float>& samples);

// Index of the first NaN or Inf sample, or -1.
int64_t first_non_finite(const std::vector<float>& samples);

// Streams frames into a WAV file as they are produced (used by executors for outputs).
class WavWriter {
 public:
  WavWriter(const std::filesystem::path& path, int sample_rate, int channels);
  ~WavWriter();
  WavWriter(const WavWriter&) = delete;
  WavWriter& operator=(const WavWriter&) = delete;
  void write(const float* interleaved, int64_t frames);
  void close();
  int64_t frames_written() const { return frames_written_; }

 private:
  void* file_ = nullptr;  // SNDFILE*, kept opaque so users need not include sndfile.h
  std::string path_;
  int channels_ = 0;
  int64_t frames_written_ = 0;
};

}  // namespace masa::audio_io
