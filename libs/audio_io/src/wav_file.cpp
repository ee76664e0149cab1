#include "masa/audio_io/wav_file.hpp"

#include <sndfile.h>

#include <algorithm>
#include <cmath>

namespace masa::audio_io {

std::vector<float> AudioData::channel(int c) const {
  std::vector<float> out(static_cast<size_t>(frames()));
  for (int64_t f = 0; f < frames(); ++f) out[static_cast<size_t>(f)] = at(f, c);
  return out;
}

namespace {

SNDFILE* open_for_reading(const std::filesystem::path& path, SF_INFO& info) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw AudioFileError(path.string() + ": no such file");
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw AudioFileError(path.string() + ": is a directory, expected an audio file");
  }
  // A FIFO (or a device) would block the read forever or give a stream of unknown length.
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw AudioFileError(path.string() + ": not a regular file (a FIFO, socket or device cannot be read as a recording)");
  }
  info = {};
  SNDFILE* f = sf_open(path.c_str(), SFM_READ, &info);
  if (f == nullptr) {
    throw AudioFileError(path.string() + ": cannot read as audio (" + sf_strerror(nullptr) + ")");
  }
  return f;
}

}  // namespace

AudioInfo read_audio_info(const std::filesystem::path& path) {
  SF_INFO info;
  SNDFILE* f = open_for_reading(path, info);
  sf_close(f);
  return {info.samplerate, info.channels, static_cast<int64_t>(info.frames)};
}

AudioData read_audio(const std::filesystem::path& path) {
  SF_INFO info;
  SNDFILE* f = open_for_reading(path, info);
  AudioData out;
  out.sample_rate = info.samplerate;
  out.channels = info.channels;
  if (info.frames <= 0) {
    sf_close(f);
    throw AudioFileError(path.string() + ": contains no audio frames");
  }
  out.samples.resize(static_cast<size_t>(info.frames) * static_cast<size_t>(info.channels));
  const sf_count_t got = sf_readf_float(f, out.samples.data(), info.frames);
  sf_close(f);
  if (got != info.frames) {
    throw AudioFileError(path.string() + ": truncated, read " + std::to_string(got) + " of " +
                         std::to_string(info.frames) + " frames");
  }
  return out;
}

AudioReader::AudioReader(const std::filesystem::path& path) : path_(path.string()) {
  SF_INFO info;
  SNDFILE* f = open_for_reading(path, info);
  if (info.frames <= 0) {
    sf_close(f);
    throw AudioFileError(path_ + ": contains no audio frames");
  }
  info_ = {info.samplerate, info.channels, static_cast<int64_t>(info.frames)};
  file_ = f;
}

AudioReader::~AudioReader() {
  if (file_ != nullptr) sf_close(static_cast<SNDFILE*>(file_));
}

int64_t AudioReader::read(float* interleaved, int64_t frames) {
  const int64_t want = std::min(frames, info_.frames - frames_read_);
  if (want <= 0) return 0;
  const sf_count_t got = sf_readf_float(static_cast<SNDFILE*>(file_), interleaved, want);
  frames_read_ += got;
  if (got != want) {
    throw AudioFileError(path_ + ": truncated, read " + std::to_string(frames_read_) + " of " +
                         std::to_string(info_.frames) + " frames");
  }
  return got;
}

int64_t first_non_finite(const std::vector<float>& samples) {
  for (size_t i = 0; i < samples.size(); ++i) {
    if (!std::isfinite(samples[i])) return static_cast<int64_t>(i);
  }
  return -1;
}

void write_wav(const std::filesystem::path& path, const AudioData& audio) {
  WavWriter w(path, audio.sample_rate, audio.channels);
  w.write(audio.samples.data(), audio.frames());
  w.close();
}

void write_wav_mono(const std::filesystem::path& path, int sample_rate, const std::vector<float>& samples) {
  WavWriter w(path, sample_rate, 1);
  w.write(samples.data(), static_cast<int64_t>(samples.size()));
  w.close();
}

WavWriter::WavWriter(const std::filesystem::path& path, int sample_rate, int channels)
    : path_(path.string()), channels_(channels) {
  if (sample_rate <= 0 || channels <= 0) {
    throw AudioFileError(path_ + ": cannot write audio with rate " + std::to_string(sample_rate) +
                         " and " + std::to_string(channels) + " channels");
  }
  SF_INFO info{};
  info.samplerate = sample_rate;
  info.channels = channels;
  info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  if (f == nullptr) throw AudioFileError(path_ + ": cannot create (" + sf_strerror(nullptr) + ")");
  // The PEAK chunk carries a timestamp: without it the same audio gives the same bytes.
  sf_command(f, SFC_SET_ADD_PEAK_CHUNK, nullptr, SF_FALSE);
  file_ = f;
}

WavWriter::~WavWriter() {
  if (file_ != nullptr) sf_close(static_cast<SNDFILE*>(file_));
}

void WavWriter::write(const float* interleaved, int64_t frames) {
  if (file_ == nullptr) throw AudioFileError(path_ + ": write after close");
  if (frames <= 0) return;
  const sf_count_t n = sf_writef_float(static_cast<SNDFILE*>(file_), interleaved, frames);
  if (n != frames) throw AudioFileError(path_ + ": write failed (" + sf_strerror(static_cast<SNDFILE*>(file_)) + ")");
  frames_written_ += frames;
}

void WavWriter::close() {
  if (file_ == nullptr) return;
  const int rc = sf_close(static_cast<SNDFILE*>(file_));
  file_ = nullptr;
  if (rc != 0) throw AudioFileError(path_ + ": close failed");
}

}  // namespace masa::audio_io
