#include "masa/dsp/resampler.hpp"

#include <soxr.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

namespace masa::dsp {

StreamResampler::~StreamResampler() {
  if (soxr_ != nullptr) soxr_delete(static_cast<soxr_t>(soxr_));
}

StreamResampler::StreamResampler(StreamResampler&& other) noexcept
    : soxr_(std::exchange(other.soxr_, nullptr)),
      params_(other.params_),
      max_output_frames_(other.max_output_frames_),
      input_total_(other.input_total_),
      output_total_(other.output_total_),
      held_(std::move(other.held_)),
      held_frames_(other.held_frames_) {}

StreamResampler& StreamResampler::operator=(StreamResampler&& other) noexcept {
  if (this != &other) {
    if (soxr_ != nullptr) soxr_delete(static_cast<soxr_t>(soxr_));
    soxr_ = std::exchange(other.soxr_, nullptr);
    params_ = other.params_;
    max_output_frames_ = other.max_output_frames_;
    input_total_ = other.input_total_;
    output_total_ = other.output_total_;
    held_ = std::move(other.held_);
    held_frames_ = other.held_frames_;
  }
  return *this;
}

void StreamResampler::configure(const ResamplerParams& params) {
  if (params.input_rate <= 0 || params.output_rate <= 0 || params.channels <= 0) {
    throw std::invalid_argument("resampler: rates and channels must be positive");
  }
  if (soxr_ != nullptr) soxr_delete(static_cast<soxr_t>(soxr_));
  soxr_ = nullptr;
  params_ = params;
  soxr_error_t err = nullptr;
  const soxr_io_spec_t io = soxr_io_spec(SOXR_FLOAT32_I, SOXR_FLOAT32_I);
  const soxr_quality_spec_t q = soxr_quality_spec(SOXR_HQ, 0);
  soxr_t s = soxr_create(params.input_rate, params.output_rate, static_cast<unsigned>(params.channels), &err, &io,
                         &q, nullptr);
  if (err != nullptr || s == nullptr) {
    throw std::runtime_error(std::string("resampler: soxr_create failed: ") + (err ? err : "unknown"));
  }
  soxr_ = s;
  const double ratio = params.output_rate / params.input_rate;
  max_output_frames_ = static_cast<size_t>(std::ceil(static_cast<double>(params.max_input_frames) * ratio)) + 64;
  // Prime soxr's internal buffers now so the first process() call does not allocate.
  std::vector<float> zeros(params.max_input_frames * static_cast<size_t>(params.channels), 0.0f);
  std::vector<float> sink(max_output_frames_ * static_cast<size_t>(params.channels));
  size_t idone = 0, odone = 0;
  soxr_process(s, zeros.data(), params.max_input_frames, &idone, sink.data(), max_output_frames_, &odone);
  soxr_clear(s);
  input_total_ = 0;
  output_total_ = 0;
  held_.assign(2 * params.max_input_frames * static_cast<size_t>(params.channels), 0.0f);
  held_frames_ = 0;
}

void StreamResampler::reset() {
  if (soxr_ != nullptr) soxr_clear(static_cast<soxr_t>(soxr_));
  input_total_ = 0;
  output_total_ = 0;
  held_frames_ = 0;
}

size_t StreamResampler::process(std::span<const float> in, std::span<float> out) {
  const size_t ch = static_cast<size_t>(params_.channels);
  const size_t frames = in.size() / ch;
  // soxr emits in bursts (0, 490, 0, 489 … frames per 1024 in at 48→16 kHz) and keeps what
  // does not fit. Asking for no more than the running quota smooths delivery to 341/342.
  input_total_ += static_cast<int64_t>(frames);
  const auto quota = static_cast<int64_t>(static_cast<double>(input_total_) * params_.output_rate / params_.input_rate);
  size_t want = std::min(static_cast<size_t>(std::max<int64_t>(0, quota - output_total_)), out.size() / ch);
  // With its output limited soxr may take fewer input frames than it is given (48→16 kHz: 1023
  // of the first 1024); those are held here and given again first, or they would be lost (the
  // whole stream then lags the input by a sample).
  const float* src = in.data();
  size_t avail = frames;
  if (held_frames_ > 0) {
    if ((held_frames_ + frames) * ch > held_.size()) want = out.size() / ch;  // never expected: drain
    const size_t room = held_.size() / ch - held_frames_;
    const size_t take = std::min(frames, room);
    std::copy_n(in.data(), take * ch, held_.begin() + static_cast<std::ptrdiff_t>(held_frames_ * ch));
    held_frames_ += take;
    src = held_.data();
    avail = held_frames_;
  }
  size_t idone = 0, odone = 0;
  soxr_process(static_cast<soxr_t>(soxr_), src, avail, &idone, out.data(), want, &odone);
  const size_t left = avail - idone;
  if (left > 0) {
    // (Overlapping ranges when src is held_ itself: std::copy moves towards the front safely.)
    std::copy(src + idone * ch, src + avail * ch, held_.begin());
  }
  held_frames_ = left;
  output_total_ += static_cast<int64_t>(odone);
  return odone;
}

size_t StreamResampler::flush(std::span<float> out) {
  const size_t ch = static_cast<size_t>(params_.channels);
  size_t idone = 0, odone = 0, written = 0;
  if (held_frames_ > 0) {
    soxr_process(static_cast<soxr_t>(soxr_), held_.data(), held_frames_, &idone, out.data(), out.size() / ch, &odone);
    std::copy(held_.begin() + static_cast<std::ptrdiff_t>(idone * ch), held_.begin() + static_cast<std::ptrdiff_t>(held_frames_ * ch),
              held_.begin());
    held_frames_ -= idone;
    written = odone;
    if (held_frames_ > 0 || written == out.size() / ch) {
      output_total_ += static_cast<int64_t>(written);
      return written;
    }
  }
  soxr_process(static_cast<soxr_t>(soxr_), nullptr, 0, &idone, out.data() + written * ch, out.size() / ch - written, &odone);
  written += odone;
  output_total_ += static_cast<int64_t>(written);
  return written;
}

double StreamResampler::delay_output_frames() const {
  return soxr_ != nullptr ? soxr_delay(static_cast<soxr_t>(soxr_)) : 0.0;
}

std::vector<float> resample(std::span<const float> in, double input_rate, double output_rate) {
  if (input_rate == output_rate) return {in.begin(), in.end()};
  const size_t out_len = static_cast<size_t>(std::llround(static_cast<double>(in.size()) * output_rate / input_rate));
  std::vector<float> out(out_len);
  size_t odone = 0;
  const soxr_io_spec_t io = soxr_io_spec(SOXR_FLOAT32_I, SOXR_FLOAT32_I);
  const soxr_quality_spec_t q = soxr_quality_spec(SOXR_HQ, 0);
  // soxr_oneshot removes the filter delay and flushes the tail itself.
  soxr_error_t err =
      soxr_oneshot(input_rate, output_rate, 1, in.data(), in.size(), nullptr, out.data(), out_len, &odone, &io, &q, nullptr);
  if (err != nullptr) throw std::runtime_error(std::string("resample: ") + err);
  out.resize(odone);
  out.resize(out_len, 0.0f);
  return out;
}

}  // namespace masa::dsp
