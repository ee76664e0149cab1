#include "masa/runtime/offline_input.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "masa/runtime/time.hpp"

namespace masa::rt {

namespace {
constexpr int64_t kReadFrames = kBlockFrames;  // source frames per file read
// Finite but absurd (a float WAV written in the wrong units): every agent would turn it into
// Inf/NaN and the run would "succeed" with nothing but NaN outputs.
constexpr float kMaxAbs = 1000.0f;  // +60 dB over full scale
}  // namespace

OfflineInput::OfflineInput(const std::filesystem::path& path, const NoticeFn& notice) : OfflineInput(path, Options{}, notice) {}

OfflineInput::OfflineInput(const std::filesystem::path& path, const Options& options, const NoticeFn& notice)
    : path_(path), options_(options), reader_(path) {
  if (options_.output_rate <= 0) throw std::invalid_argument("OfflineInput: the output rate must be positive");
  const auto& info = reader_.info();
  const size_t ch = static_cast<size_t>(info.channels);
  raw_.resize(static_cast<size_t>(kReadFrames) * ch);
  converted_.resize(raw_.size());
  const int out_rate = options_.output_rate;
  convert_ = info.sample_rate != out_rate;
  total_ = info.frames;
  if (convert_) {
    if (notice)
      notice(path.string() + ": sample rate " + std::to_string(info.sample_rate) + " Hz, resampling to " + std::to_string(out_rate) + " Hz");
    total_ = std::llround(static_cast<double>(info.frames) * out_rate / info.sample_rate);
    dsp::ResamplerParams p;
    p.input_rate = info.sample_rate;
    p.output_rate = out_rate;
    p.channels = info.channels;
    p.max_input_frames = static_cast<size_t>(kReadFrames);
    resampler_.configure(p);
    converted_.resize(resampler_.max_output_frames() * ch);
  }
}

void OfflineInput::check(const float* x, int64_t frames) const {
  const int ch = reader_.info().channels;
  const int64_t first = reader_.frames_read() - frames;
  for (int64_t i = 0; i < frames * ch; ++i) {
    const float v = x[i];
    if (std::isfinite(v) && std::abs(v) <= kMaxAbs) continue;
    const int64_t frame = first + i / ch;
    const int channel = static_cast<int>(i % ch);
    if (!std::isfinite(v)) {
      char t[32];
      std::snprintf(t, sizeof t, "%.6f", static_cast<double>(frame) / reader_.info().sample_rate);
      throw audio_io::AudioFileError(path_.string() + ": sample " + std::to_string(frame) + " (t = " + t + " s) of channel " +
                                     std::to_string(channel) + " is " + (std::isnan(v) ? "NaN" : "infinite") +
                                     "; the " + options_.role + " must be finite");
    }
    throw audio_io::AudioFileError(path_.string() + ": sample " + std::to_string(frame) + " of channel " +
                                   std::to_string(channel) + " is " + std::to_string(v) + "; " + options_.role +
                                   " samples must lie within ±1000 (full scale is ±1)");
  }
}

bool OfflineInput::refill() {
  converted_at_ = 0;
  converted_frames_ = 0;
  const size_t ch = static_cast<size_t>(channels());
  while (converted_frames_ == 0) {
    if (source_done_) {
      if (!convert_) return false;
      converted_frames_ = resampler_.flush(converted_);
      return converted_frames_ > 0;
    }
    const int64_t got = reader_.read(raw_.data(), kReadFrames);
    if (got == 0) {
      source_done_ = true;
      continue;
    }
    check(raw_.data(), got);
    if (!convert_) {
      std::copy_n(raw_.begin(), static_cast<size_t>(got) * ch, converted_.begin());
      converted_frames_ = static_cast<size_t>(got);
    } else {
      converted_frames_ = resampler_.process({raw_.data(), static_cast<size_t>(got) * ch}, converted_);
    }
  }
  return true;
}

size_t OfflineInput::read(std::span<float* const> planar) {
  const size_t ch = static_cast<size_t>(channels());
  size_t n = 0;
  while (n < static_cast<size_t>(kBlockFrames) && produced_ < total_) {
    if (converted_at_ == converted_frames_ && !refill()) {
      // The converter gave fewer frames than the exact length: pad with silence to it.
      for (size_t c = 0; c < ch; ++c) planar[c][n] = 0.0f;
    } else {
      for (size_t c = 0; c < ch; ++c) planar[c][n] = converted_[converted_at_ * ch + c];
      ++converted_at_;
    }
    ++n;
    ++produced_;
  }
  return n;
}

audio_io::AudioData read_offline_input(const std::filesystem::path& path, const OfflineInput::NoticeFn& notice) {
  OfflineInput in(path, notice);
  audio_io::AudioData out;
  out.sample_rate = kSampleRate;
  out.channels = in.channels();
  const auto ch = static_cast<size_t>(in.channels());
  out.samples.resize(static_cast<size_t>(in.frames()) * ch);
  std::vector<std::vector<float>> block(ch, std::vector<float>(kBlockFrames));
  std::vector<float*> ptrs;
  for (auto& b : block) ptrs.push_back(b.data());
  size_t at = 0;
  for (size_t n; (n = in.read(ptrs)) > 0; at += n)
    for (size_t i = 0; i < n; ++i)
      for (size_t c = 0; c < ch; ++c) out.samples[(at + i) * ch + c] = block[c][i];
  return out;
}

}  // namespace masa::rt
