#include "masa/enhancement/demucs_stream.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace masa::enhancement {

namespace {
void check_streamable(const DemucsConfig& c) {
  c.validate();
  if (c.chin != 1 || c.chout != 1) throw std::invalid_argument("Demucs stream: the model must be mono (chin = chout = 1)");
  if (!c.causal) throw std::invalid_argument("Demucs stream: the model must be causal (a BiLSTM needs the whole signal)");
}

// How many outputs the stream has produced after n inputs, stage by stage, mirroring the
// streams' own rules (Upsample2Stream, Conv1dStream, ConvTranspose1dStream, Downsample2Stream).
struct StreamCounts {
  int64_t produced = 0;
  std::vector<int64_t> encoded, decoded;  // per level: skip frames written, frames read
};

StreamCounts count_stream(const DemucsConfig& c, int64_t n) {
  StreamCounts r;
  r.encoded.assign(static_cast<size_t>(c.depth), 0);
  r.decoded.assign(static_cast<size_t>(c.depth), 0);
  for (int s = 1; s < c.resample; s *= 2) n = 2 * std::max<int64_t>(0, n - Upsample2Stream::kDelay);
  for (int i = 0; i < c.depth; ++i) {
    n = n < c.kernel_size ? 0 : (n - c.kernel_size) / c.stride + 1;
    r.encoded[static_cast<size_t>(i)] = n;
  }
  for (int i = c.depth; i-- > 0;) {
    r.decoded[static_cast<size_t>(i)] = n;
    n *= c.stride;
  }
  for (int s = 1; s < c.resample; s *= 2) n = n < Downsample2Stream::kDelay + 1 ? 0 : (n - Downsample2Stream::kDelay - 1) / 2 + 1;
  r.produced = n;
  return r;
}

// The counts repeat with the total stride; a few periods past the resamplers' delays cover every case.
int64_t count_horizon(const DemucsConfig& c) {
  int64_t period = c.resample;
  for (int i = 0; i < c.depth; ++i) period *= c.stride;
  return 4 * period + 4 * kSincTaps + 16;
}
}  // namespace

int demucs_stream_latency(const DemucsConfig& c) {
  check_streamable(c);
  int64_t lag = 0;
  for (int64_t n = 0, end = count_horizon(c); n <= end; ++n) lag = std::max(lag, n - count_stream(c, n).produced);
  return static_cast<int>(lag);
}

namespace detail {

// ---------------------------------------------------------------- one stack
void StackStream::configure(const DemucsStack& s, const DemucsConfig& c, int max_chunk) {
  check_streamable(c);
  if (max_chunk < 1) throw std::invalid_argument("Demucs stream: max_chunk must be >= 1");
  const auto h = c.channels();
  const int L = c.depth, K = c.kernel_size, S = c.stride, g = c.glu ? 2 : 1;
  const size_t stages = c.resample == 1 ? 0 : (c.resample == 2 ? 1 : 2);
  up_.assign(stages, Upsample2Stream{});
  down_.assign(stages, Downsample2Stream{});
  // Per call: samples after each upsampler, then frames out of each encoder level.
  int n = max_chunk;
  for (size_t k = 0; k < up_.size(); ++k) {
    up_[k].reserve(n);
    n *= 2;
  }
  size_t big = static_cast<size_t>(n);
  levels_.clear();
  levels_.resize(static_cast<size_t>(L));
  // The most skip frames waiting between encoder and decoder, over every input length.
  std::vector<int64_t> waiting(static_cast<size_t>(L), 0);
  for (int64_t t = 0, end = count_horizon(c); t <= end; ++t) {
    const auto now = count_stream(c, t);
    for (int i = 0; i < L; ++i) {
      const auto k = static_cast<size_t>(i);
      waiting[k] = std::max(waiting[k], now.encoded[k] - now.decoded[k]);
    }
  }
  std::vector<int> enc_out(static_cast<size_t>(L));
  for (int i = 0; i < L; ++i) {
    const auto& E = s.encoder[static_cast<size_t>(i)];
    auto& lv = levels_[static_cast<size_t>(i)];
    const int hi = h[static_cast<size_t>(i)];
    lv.conv.reserve(E.conv, n);
    const int m = (K - 1 + n) / S + 1;
    E.conv1x1.reserve(gemm_, m);
    lv.skip_capacity = static_cast<int>(waiting[static_cast<size_t>(i)]) + m;
    lv.skip.assign(static_cast<size_t>(hi) * lv.skip_capacity, 0.0f);
    big = std::max({big, static_cast<size_t>(E.conv.in) * n, static_cast<size_t>(g) * hi * m});
    enc_out[static_cast<size_t>(i)] = m;
    n = m;
  }
  max_top_ = n;
  // Decoder level i reads at most S^(L−1−i) · max_top frames in one call (catching up included).
  int f = max_top_;
  for (int i = L; i-- > 0;) {
    const auto& D = s.decoder[static_cast<size_t>(i)];
    auto& lv = levels_[static_cast<size_t>(i)];
    f = std::min(f, lv.skip_capacity);
    D.conv1x1.reserve(gemm_, f);
    lv.convt.reserve(D.convt, f);
    big = std::max({big, static_cast<size_t>(g) * D.convt.in * f, static_cast<size_t>(D.convt.out) * f * S});
    f *= S;
  }
  a_.assign(big, 0.0f);
  b_.assign(big, 0.0f);
  c_.assign(big, 0.0f);
  for (size_t k = 0; k < down_.size(); ++k) down_[k].reserve(static_cast<int>(big));
  reset();
}

void StackStream::reset() {
  for (auto& u : up_) u.reset();
  for (auto& d : down_) d.reset();
  for (auto& lv : levels_) {
    lv.conv.reset();
    lv.convt.reset();
    lv.skip_frames = 0;
  }
}

void StackStream::drop_skips() {
  for (auto& lv : levels_) lv.skip_frames = 0;
}

const float* StackStream::encode(const DemucsStack& s, const DemucsConfig& c, const float* x, int n, int& frames) {
  if (!up_.empty()) {
    n = up_[0].process(x, n, a_.data());
    x = a_.data();
    if (up_.size() == 2) {
      n = up_[1].process(a_.data(), n, b_.data());
      x = b_.data();
    }
  }
  for (size_t i = 0; i < levels_.size(); ++i) {
    const auto& E = s.encoder[i];
    auto& lv = levels_[i];
    const int hi = E.conv.out;
    // The upsampled input may sit in a_ or b_: the convolution's output goes to c_.
    const int m = lv.conv.process(E.conv, x, n, c_.data());
    if (lv.skip_frames + m > lv.skip_capacity) throw std::logic_error("Demucs stream: skip buffer too small");
    float* skip = lv.skip.data() + static_cast<size_t>(lv.skip_frames) * hi;
    if (m > 0) {
      nn::relu_inplace(c_.data(), static_cast<int64_t>(hi) * m);
      if (c.glu) {
        E.conv1x1.forward(c_.data(), m, a_.data(), gemm_);
        nn::glu(a_.data(), hi, m, skip);
      } else {
        E.conv1x1.forward(c_.data(), m, skip, gemm_);
        nn::relu_inplace(skip, static_cast<int64_t>(hi) * m);
      }
    }
    lv.skip_frames += m;
    x = skip;
    n = m;
  }
  frames = n;
  return x;
}

int StackStream::decode(const DemucsStack& s, const DemucsConfig& c, const float* x, int frames, float* out) {
  const float* cur = x;
  int f = frames;
  for (size_t ii = levels_.size(); ii-- > 0;) {
    const auto& D = s.decoder[ii];
    auto& lv = levels_[ii];
    const int hi = D.convt.in;
    if (f > lv.skip_frames) throw std::logic_error("Demucs stream: decoder ahead of its skip");
    if (f == 0) return 0;
    const size_t cnt = static_cast<size_t>(hi) * f;
    for (size_t k = 0; k < cnt; ++k) a_[k] = cur[k] + lv.skip[k];
    lv.skip_frames -= f;
    std::memmove(lv.skip.data(), lv.skip.data() + cnt, sizeof(float) * static_cast<size_t>(lv.skip_frames) * hi);
    if (c.glu) {
      D.conv1x1.forward(a_.data(), f, b_.data(), gemm_);
      nn::glu(b_.data(), hi, f, c_.data());
    } else {
      D.conv1x1.forward(a_.data(), f, c_.data(), gemm_);
      nn::relu_inplace(c_.data(), static_cast<int64_t>(cnt));
    }
    f = lv.convt.process(D.convt, c_.data(), f, a_.data());
    if (D.relu) nn::relu_inplace(a_.data(), static_cast<int64_t>(D.convt.out) * f);
    cur = a_.data();
  }
  if (!down_.empty()) {
    f = down_[0].process(a_.data(), f, b_.data());
    cur = b_.data();
    if (down_.size() == 2) {
      f = down_[1].process(b_.data(), f, c_.data());
      cur = c_.data();
    }
  }
  std::memcpy(out, cur, sizeof(float) * static_cast<size_t>(f));
  return f;
}

// ---------------------------------------------------------------- normaliser, delay
void StreamNormaliser::configure(const DemucsConfig& c, int max_chunk, int latency, double norm_time_s) {
  if (!(norm_time_s > 0.0)) throw std::invalid_argument("Demucs stream: norm_time_s must be positive");
  on_ = c.normalize;
  floor_ = c.floor;
  decay_ = std::exp(-1.0 / (norm_time_s * c.sample_rate));
  sigma_.assign(static_cast<size_t>(latency + max_chunk + 1), 1.0f);
  reset();
}

void StreamNormaliser::reset() {
  ema_ = 0.0;
  weight_ = 0.0;
  in_ = 0;
  out_ = 0;
  std::fill(sigma_.begin(), sigma_.end(), 1.0f);
}

void StreamNormaliser::normalise(const float* in, int n, float* out) {
  const auto size = static_cast<int64_t>(sigma_.size());
  for (int k = 0; k < n; ++k) {
    float sigma = 1.0f, scale = 1.0f;
    if (on_) {
      const double x = in[k];
      ema_ = decay_ * ema_ + (1.0 - decay_) * x * x;
      weight_ = decay_ * weight_ + (1.0 - decay_);  // 1 − decayᵗ: the running mean without its start-up bias
      const double sd = std::sqrt(ema_ / weight_);
      sigma = static_cast<float>(sd);
      scale = static_cast<float>(1.0 / (floor_ + sd));
    }
    sigma_[static_cast<size_t>((in_ + k) % size)] = sigma;
    out[k] = in[k] * scale;
  }
  in_ += n;
}

void StreamNormaliser::restore(float* y, int n) {
  const auto size = static_cast<int64_t>(sigma_.size());
  if (on_) {
    for (int k = 0; k < n; ++k) y[k] *= sigma_[static_cast<size_t>((out_ + k) % size)];
  }
  out_ += n;
}

void StreamDelay::configure(int latency, int max_chunk) {
  latency_ = latency;
  fifo_.assign(static_cast<size_t>(latency + 2 * max_chunk), 0.0f);
  reset();
}

void StreamDelay::reset() {
  std::fill(fifo_.begin(), fifo_.end(), 0.0f);
  count_ = latency_;  // the output before the stream's first sample is silence
}

void StreamDelay::push(const float* y, int n) {
  if (count_ + n > static_cast<int>(fifo_.size())) throw std::logic_error("Demucs stream: output FIFO overflow");
  std::memcpy(fifo_.data() + count_, y, sizeof(float) * static_cast<size_t>(n));
  count_ += n;
}

void StreamDelay::pop(float* out, int n) {
  if (n > count_) throw std::logic_error("Demucs stream: latency too small for this chunk");
  std::memcpy(out, fifo_.data(), sizeof(float) * static_cast<size_t>(n));
  count_ -= n;
  std::memmove(fifo_.data(), fifo_.data() + n, sizeof(float) * static_cast<size_t>(count_));
}

}  // namespace detail

namespace {
// out = dry·(input delayed by the latency) + (1 − dry)·out.
void mix_dry(detail::StreamDelay& line, const float* in, int n, float dry, std::vector<float>& delayed, float* out) {
  line.push(in, n);
  line.pop(delayed.data(), n);
  if (dry == 0.0f) return;
  for (int k = 0; k < n; ++k) out[k] = dry * delayed[static_cast<size_t>(k)] + (1.0f - dry) * out[k];
}
}  // namespace

// ---------------------------------------------------------------- Demucs
void DemucsStream::configure(const DemucsWeights& w, int max_chunk, double norm_time_s) {
  w_ = &w;
  max_chunk_ = max_chunk;
  stack_.configure(w.stack, w.config, max_chunk);
  latency_ = demucs_stream_latency(w.config);
  norm_.configure(w.config, max_chunk, latency_, norm_time_s);
  delay_.configure(latency_, max_chunk);
  dry_delay_.configure(latency_, max_chunk);
  delayed_.assign(static_cast<size_t>(max_chunk), 0.0f);
  lstm_.reserve(w.lstm.lstm, stack_.max_bottleneck_frames());
  scaled_.assign(static_cast<size_t>(max_chunk), 0.0f);
  lstm_out_.assign(static_cast<size_t>(w.lstm.lstm.output_size()) * stack_.max_bottleneck_frames(), 0.0f);
  produced_.assign(static_cast<size_t>(latency_ + 2 * max_chunk), 0.0f);
  reset();
}

void DemucsStream::reset() {
  stack_.reset();
  norm_.reset();
  delay_.reset();
  dry_delay_.reset();
  lstm_.reset();
}

void DemucsStream::process(std::span<const float> in, std::span<float> out, float dry) {
  const int n = static_cast<int>(in.size());
  if (n > max_chunk_ || out.size() < in.size()) throw std::logic_error("DemucsStream::process: chunk too long or output too short");
  if (n == 0) return;
  const auto& c = w_->config;
  norm_.normalise(in.data(), n, scaled_.data());
  int frames = 0;
  const float* top = stack_.encode(w_->stack, c, scaled_.data(), n, frames);
  int got = 0;
  if (frames > 0) {
    lstm_.forward(w_->lstm.lstm, top, frames, lstm_out_.data());
    got = stack_.decode(w_->stack, c, lstm_out_.data(), frames, produced_.data());
  }
  norm_.restore(produced_.data(), got);
  delay_.push(produced_.data(), got);
  delay_.pop(out.data(), n);
  mix_dry(dry_delay_, in.data(), n, dry, delayed_, out.data());
}

// ---------------------------------------------------------------- DemucsMix
void DemucsMixStream::configure(const DemucsMixWeights& w, int max_chunk, double norm_time_s) {
  w_ = &w;
  max_chunk_ = max_chunk;
  target_.configure(w.target, w.config, max_chunk);
  interf_.configure(w.interference, w.config, max_chunk);
  latency_ = demucs_stream_latency(w.config);
  norm_target_.configure(w.config, max_chunk, latency_, norm_time_s);
  norm_interf_.configure(w.config, max_chunk, latency_, norm_time_s);
  delay_.configure(latency_, max_chunk);
  dry_delay_.configure(latency_, max_chunk);
  delayed_.assign(static_cast<size_t>(max_chunk), 0.0f);
  bottleneck_ = w.config.bottleneck();
  const int frames = target_.max_bottleneck_frames();
  const size_t D = static_cast<size_t>(bottleneck_);
  lstm_.reserve(w.lstm.lstm, frames);
  scaled_t_.assign(static_cast<size_t>(max_chunk), 0.0f);
  scaled_i_.assign(static_cast<size_t>(max_chunk), 0.0f);
  concat_.assign(2 * D * frames, 0.0f);
  lstm_out_.assign(static_cast<size_t>(w.lstm.lstm.output_size()) * frames, 0.0f);
  split_.assign(D * frames, 0.0f);
  produced_.assign(static_cast<size_t>(latency_ + 2 * max_chunk), 0.0f);
  reset();
}

void DemucsMixStream::reset() {
  target_.reset();
  interf_.reset();
  norm_target_.reset();
  norm_interf_.reset();
  delay_.reset();
  dry_delay_.reset();
  lstm_.reset();
}

void DemucsMixStream::process(std::span<const float> target, std::span<const float> interference,
                              std::span<float> speech, float dry) {
  const int n = static_cast<int>(target.size());
  if (n > max_chunk_ || interference.size() != target.size() || speech.size() < target.size()) {
    throw std::logic_error("DemucsMixStream::process: bad chunk sizes");
  }
  if (n == 0) return;
  const auto& c = w_->config;
  norm_target_.normalise(target.data(), n, scaled_t_.data());
  norm_interf_.normalise(interference.data(), n, scaled_i_.data());
  int fx = 0, fi = 0;
  const float* tx = target_.encode(w_->target, c, scaled_t_.data(), n, fx);
  const float* ti = interf_.encode(w_->interference, c, scaled_i_.data(), n, fi);
  if (fx != fi) throw std::logic_error("DemucsMixStream: the two encoders disagree on frames");
  int got = 0;
  if (fx > 0) {
    const size_t D = static_cast<size_t>(bottleneck_);
    for (int t = 0; t < fx; ++t) {  // channel concatenation [target; interference]
      std::memcpy(concat_.data() + 2 * D * t, tx + D * t, sizeof(float) * D);
      std::memcpy(concat_.data() + 2 * D * t + D, ti + D * t, sizeof(float) * D);
    }
    lstm_.forward(w_->lstm.lstm, concat_.data(), fx, lstm_out_.data());
    for (int t = 0; t < fx; ++t) std::memcpy(split_.data() + D * t, lstm_out_.data() + 2 * D * t, sizeof(float) * D);
    got = target_.decode(w_->target, c, split_.data(), fx, produced_.data());
    // The interference stack's skips are never read (its decoder is not run): drop them.
    interf_.drop_skips();
  }
  norm_target_.restore(produced_.data(), got);
  delay_.push(produced_.data(), got);
  delay_.pop(speech.data(), n);
  mix_dry(dry_delay_, target.data(), n, dry, delayed_, speech.data());
}

}  // namespace masa::enhancement
