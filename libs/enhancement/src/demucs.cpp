#include "masa/enhancement/demucs.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "masa/enhancement/sinc_resampler.hpp"

namespace masa::enhancement {

// ---------------------------------------------------------------- loading
DemucsStack DemucsStack::load(const nn::SafeTensors& st, const DemucsConfig& c, const std::string& enc,
                              const std::string& dec) {
  const auto h = c.channels();
  const int L = c.depth, K = c.kernel_size, S = c.stride, g = c.glu ? 2 : 1;
  DemucsStack s;
  s.encoder.resize(static_cast<size_t>(L));
  s.decoder.resize(static_cast<size_t>(L));
  for (int i = 0; i < L; ++i) {
    const int ci = i == 0 ? c.chin : h[static_cast<size_t>(i - 1)];
    const int oi = i == 0 ? c.chout : h[static_cast<size_t>(i - 1)];
    const int hi = h[static_cast<size_t>(i)];
    const std::string e = enc + "." + std::to_string(i), d = dec + "." + std::to_string(L - 1 - i);
    auto& E = s.encoder[static_cast<size_t>(i)];
    E.conv = nn::Conv1d::load(st, e + ".0", ci, hi, K, S);
    E.conv1x1 = nn::Conv1d::load(st, e + ".2", hi, g * hi, 1, 1);
    auto& D = s.decoder[static_cast<size_t>(i)];
    D.conv1x1 = nn::Conv1d::load(st, d + ".0", hi, g * hi, 1, 1);
    D.convt = nn::ConvTranspose1d::load(st, d + ".2", hi, oi, K, S);
    D.relu = i > 0;
  }
  return s;
}

DemucsBottleneck DemucsBottleneck::load(const nn::SafeTensors& st, const DemucsConfig& c, const std::string& prefix,
                                        int dim) {
  DemucsBottleneck b;
  b.lstm = nn::Lstm::load(st, prefix + ".lstm", dim, dim, c.lstm_layers, !c.causal);
  b.has_linear = !c.causal;
  if (b.has_linear) b.linear = nn::Linear::load(st, prefix + ".linear", 2 * dim, dim);
  return b;
}

namespace {
void check_architecture(const nn::SafeTensors& st, const char* arch) {
  const std::string& a = st.meta("architecture");
  if (a != arch) {
    throw nn::WeightError(st.path().string() + ": architecture is '" + a + "', expected '" + arch + "'");
  }
}
}  // namespace

DemucsWeights DemucsWeights::load(const nn::SafeTensors& st) {
  check_architecture(st, kArchDemucs);
  return load(st, DemucsConfig::from_metadata(st));
}

DemucsWeights DemucsWeights::load(const nn::SafeTensors& st, const DemucsConfig& config) {
  config.validate();
  DemucsWeights w;
  w.config = config;
  w.stack = DemucsStack::load(st, config, "encoder", "decoder");
  w.lstm = DemucsBottleneck::load(st, config, "lstm", config.bottleneck());
  return w;
}

DemucsMixWeights DemucsMixWeights::load(const nn::SafeTensors& st) {
  check_architecture(st, kArchDemucsMix);
  return load(st, DemucsConfig::from_metadata(st));
}

DemucsMixWeights DemucsMixWeights::load(const nn::SafeTensors& st, const DemucsConfig& config) {
  config.validate();
  if (config.chin != 1 || config.chout != 1) throw std::invalid_argument("DemucsMix: chin and chout must be 1");
  DemucsMixWeights w;
  w.config = config;
  w.target = DemucsStack::load(st, config, "encoder", "decoder");
  w.interference = DemucsStack::load(st, config, "encoder_int", "decoder_int");
  w.lstm = DemucsBottleneck::load(st, config, "lstm_can", 2 * config.bottleneck());
  return w;
}

// ---------------------------------------------------------------- one stack
namespace detail {

void StackRunner::configure(const DemucsStack& s, const DemucsConfig& c, int max_length, nn::Gemm& gemm) {
  const auto h = c.channels();
  const int L = c.depth, R = c.resample, g = c.glu ? 2 : 1;
  const int P = c.valid_length(max_length);
  input_.assign(static_cast<size_t>(P) * c.chin, 0.0f);
  up_a_.assign(static_cast<size_t>(R) * P * c.chin, 0.0f);
  up_b_.assign(static_cast<size_t>(R) * P * c.chin, 0.0f);
  skips_.assign(static_cast<size_t>(L), {});
  skip_frames_.assign(static_cast<size_t>(L), 0);
  size_t big = static_cast<size_t>(R) * P * std::max(c.chin, c.chout);
  int n = R * P;
  for (int i = 0; i < L; ++i) {
    const auto& E = s.encoder[static_cast<size_t>(i)];
    const auto& D = s.decoder[static_cast<size_t>(i)];
    const int m = E.conv.output_frames(n);
    const int hi = h[static_cast<size_t>(i)];
    skips_[static_cast<size_t>(i)].assign(static_cast<size_t>(hi) * m, 0.0f);
    big = std::max({big, static_cast<size_t>(g) * hi * m, static_cast<size_t>(E.conv.in) * n,
                    static_cast<size_t>(D.convt.out) * D.convt.output_frames(m)});
    E.conv.reserve(gemm, m);
    E.conv1x1.reserve(gemm, m);
    D.conv1x1.reserve(gemm, m);
    D.convt.reserve(gemm, m);
    n = m;
  }
  tmp_a_.assign(big, 0.0f);
  tmp_b_.assign(big, 0.0f);
  tmp_c_.assign(big, 0.0f);
}

const float* StackRunner::encode(const DemucsStack& s, const DemucsConfig& c, const float* in, int length,
                                 int& frames, const nn::Gemm& gemm) {
  const int C = c.chin, R = c.resample;
  length_ = length;
  padded_ = c.valid_length(length);
  if (static_cast<size_t>(padded_) * C > input_.size()) throw std::logic_error("Demucs: block longer than configured");
  // Normalisation by the unbiased std of the channel mean (PyTorch's default std).
  std_ = 1.0;
  if (c.normalize) {
    double sum = 0.0, sq = 0.0;
    for (int t = 0; t < length; ++t) {
      double m = 0.0;
      for (int ch = 0; ch < C; ++ch) m += in[static_cast<size_t>(t) * C + ch];
      m /= C;
      sum += m;
      sq += m * m;
    }
    const double mean = length > 0 ? sum / length : 0.0;
    std_ = length > 1 ? std::sqrt(std::max(0.0, (sq - length * mean * mean) / (length - 1))) : 0.0;
  }
  const float scale = c.normalize ? static_cast<float>(1.0 / (c.floor + std_)) : 1.0f;
  const size_t used = static_cast<size_t>(length) * C;
  for (size_t k = 0; k < used; ++k) input_[k] = in[k] * scale;
  std::fill(input_.begin() + static_cast<std::ptrdiff_t>(used),
            input_.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(padded_) * C), 0.0f);
  const float* x = input_.data();
  int n = padded_;
  if (R >= 2) {
    upsample2(input_.data(), n, C, R == 4 ? up_b_.data() : up_a_.data());
    n *= 2;
    if (R == 4) {
      upsample2(up_b_.data(), n, C, up_a_.data());
      n *= 2;
    }
    x = up_a_.data();
  }
  for (size_t i = 0; i < s.encoder.size(); ++i) {
    const auto& E = s.encoder[i];
    const int m = E.conv.output_frames(n);
    E.conv.forward(x, n, tmp_a_.data(), gemm);
    nn::relu_inplace(tmp_a_.data(), static_cast<int64_t>(E.conv.out) * m);
    float* skip = skips_[i].data();
    if (c.glu) {
      E.conv1x1.forward(tmp_a_.data(), m, tmp_b_.data(), gemm);
      nn::glu(tmp_b_.data(), E.conv.out, m, skip);
    } else {
      E.conv1x1.forward(tmp_a_.data(), m, skip, gemm);
      nn::relu_inplace(skip, static_cast<int64_t>(E.conv.out) * m);
    }
    skip_frames_[i] = m;
    x = skip;
    n = m;
  }
  frames = n;
  return x;
}

void StackRunner::decode(const DemucsStack& s, const DemucsConfig& c, const float* x, int frames, float* out,
                         const nn::Gemm& gemm) {
  int n = frames;
  const float* cur_in = x;
  for (size_t ii = s.decoder.size(); ii-- > 0;) {
    const auto& D = s.decoder[ii];
    const int hi = D.convt.in;
    if (n > skip_frames_[ii]) throw std::logic_error("Demucs: decoder longer than its skip");
    // x + skip[:, :n]
    const float* skip = skips_[ii].data();
    const size_t cnt = static_cast<size_t>(hi) * n;
    for (size_t k = 0; k < cnt; ++k) tmp_a_[k] = cur_in[k] + skip[k];
    const float* act;
    if (c.glu) {
      D.conv1x1.forward(tmp_a_.data(), n, tmp_b_.data(), gemm);
      nn::glu(tmp_b_.data(), hi, n, tmp_c_.data());
      act = tmp_c_.data();
    } else {
      D.conv1x1.forward(tmp_a_.data(), n, tmp_c_.data(), gemm);
      nn::relu_inplace(tmp_c_.data(), static_cast<int64_t>(cnt));
      act = tmp_c_.data();
    }
    D.convt.forward(act, n, tmp_a_.data(), gemm);
    n = D.convt.output_frames(n);
    if (D.relu) nn::relu_inplace(tmp_a_.data(), static_cast<int64_t>(D.convt.out) * n);
    cur_in = tmp_a_.data();
  }
  const int C = c.chout;
  const float* y = tmp_a_.data();
  if (c.resample >= 2) {
    downsample2(tmp_a_.data(), n, C, tmp_b_.data());
    n = (n + 1) / 2;
    y = tmp_b_.data();
    if (c.resample == 4) {
      downsample2(tmp_b_.data(), n, C, tmp_c_.data());
      n = (n + 1) / 2;
      y = tmp_c_.data();
    }
  }
  const float gain = c.normalize ? static_cast<float>(std_) : 1.0f;
  const size_t used = static_cast<size_t>(length_) * C;
  for (size_t k = 0; k < used; ++k) out[k] = y[k] * gain;
}

}  // namespace detail

// ---------------------------------------------------------------- Demucs
namespace {
int reserve_bottleneck(const DemucsBottleneck& b, const DemucsConfig& c, int max_length, nn::LstmState& lstm,
                       nn::Gemm& gemm) {
  // Bottleneck frames for the longest block.
  int n = c.valid_length(max_length) * c.resample;
  for (int i = 0; i < c.depth; ++i) n = (n - c.kernel_size) / c.stride + 1;
  lstm.reserve(b.lstm, n);
  if (b.has_linear) b.linear.reserve(gemm, n);
  return n;
}

const float* run_bottleneck(const DemucsBottleneck& b, nn::LstmState& lstm, const float* x, int frames,
                            std::vector<float>& lstm_out, std::vector<float>& linear_out, const nn::Gemm& gemm) {
  lstm.reset();  // each block is an independent offline pass
  lstm.forward(b.lstm, x, frames, lstm_out.data());
  if (!b.has_linear) return lstm_out.data();
  b.linear.forward(lstm_out.data(), frames, linear_out.data(), gemm);
  return linear_out.data();
}
}  // namespace

void Demucs::configure(const DemucsWeights& w, int max_length) {
  if (max_length < 1) throw std::invalid_argument("Demucs: max_length must be >= 1");
  w_ = &w;
  max_length_ = max_length;
  stack_.configure(w.stack, w.config, max_length, gemm_);
  const int n = reserve_bottleneck(w.lstm, w.config, max_length, lstm_, gemm_);
  lstm_out_.assign(static_cast<size_t>(w.lstm.lstm.output_size()) * n, 0.0f);
  linear_out_.assign(static_cast<size_t>(w.config.bottleneck()) * n, 0.0f);
}

void Demucs::process(std::span<const float> in, std::span<float> out) {
  const auto& c = w_->config;
  const int length = static_cast<int>(in.size() / static_cast<size_t>(c.chin));
  if (length > max_length_ || out.size() < static_cast<size_t>(length) * c.chout) {
    throw std::logic_error("Demucs::process: block longer than configured or output too short");
  }
  if (length == 0) return;
  int frames = 0;
  const float* top = stack_.encode(w_->stack, c, in.data(), length, frames, gemm_);
  const float* y = run_bottleneck(w_->lstm, lstm_, top, frames, lstm_out_, linear_out_, gemm_);
  stack_.decode(w_->stack, c, y, frames, out.data(), gemm_);
}

// ---------------------------------------------------------------- DemucsMix
void DemucsMix::configure(const DemucsMixWeights& w, int max_length) {
  if (max_length < 1) throw std::invalid_argument("DemucsMix: max_length must be >= 1");
  w_ = &w;
  max_length_ = max_length;
  target_.configure(w.target, w.config, max_length, gemm_);
  interf_.configure(w.interference, w.config, max_length, gemm_);
  const int n = reserve_bottleneck(w.lstm, w.config, max_length, lstm_, gemm_);
  bottleneck_ = w.config.bottleneck();
  const size_t D = static_cast<size_t>(bottleneck_);
  concat_.assign(2 * D * n, 0.0f);
  lstm_out_.assign(static_cast<size_t>(w.lstm.lstm.output_size()) * n, 0.0f);
  linear_out_.assign(2 * D * n, 0.0f);
  split_a_.assign(D * n, 0.0f);
  split_b_.assign(D * n, 0.0f);
}

void DemucsMix::process(std::span<const float> target, std::span<const float> interference, std::span<float> speech,
                        std::span<float> noise) {
  const auto& c = w_->config;
  const int length = static_cast<int>(target.size());
  if (length > max_length_ || interference.size() != target.size() || speech.size() < target.size() ||
      (!noise.empty() && noise.size() < target.size())) {
    throw std::logic_error("DemucsMix::process: bad block sizes");
  }
  if (length == 0) return;
  int fx = 0, fi = 0;
  const float* tx = target_.encode(w_->target, c, target.data(), length, fx, gemm_);
  const float* ti = interf_.encode(w_->interference, c, interference.data(), length, fi, gemm_);
  const size_t D = static_cast<size_t>(bottleneck_);
  for (int t = 0; t < fx; ++t) {  // channel concatenation [target; interference]
    std::memcpy(concat_.data() + 2 * D * t, tx + D * t, sizeof(float) * D);
    std::memcpy(concat_.data() + 2 * D * t + D, ti + D * t, sizeof(float) * D);
  }
  const float* y = run_bottleneck(w_->lstm, lstm_, concat_.data(), fx, lstm_out_, linear_out_, gemm_);
  for (int t = 0; t < fx; ++t) {
    std::memcpy(split_a_.data() + D * t, y + 2 * D * t, sizeof(float) * D);
    std::memcpy(split_b_.data() + D * t, y + 2 * D * t + D, sizeof(float) * D);
  }
  target_.decode(w_->target, c, split_a_.data(), fx, speech.data(), gemm_);
  // The noise decoder only matters for training; skip it when the caller does not want it.
  if (!noise.empty()) interf_.decode(w_->interference, c, split_b_.data(), fx, noise.data(), gemm_);
}

}  // namespace masa::enhancement
