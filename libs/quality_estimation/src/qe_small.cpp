#include "masa/quality_estimation/qe_small.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "masa/dsp/real_fft.hpp"

namespace masa::quality {

namespace {
constexpr int kPad = (kQeKernel - 1) / 2;  // "same" padding of both convolutions
constexpr int kFeatures = 2 * kQeGruHidden;

int conv2_frames(int frames) { return (frames + 2 * kPad - kQeKernel) / 2 + 1; }

void require_meta(const nn::SafeTensors& st, const std::string& key, const std::string& expected) {
  const std::string& v = st.meta(key);
  if (v != expected) {
    throw nn::WeightError(st.path().string() + ": metadata '" + key + "' is '" + v + "', expected '" + expected + "'");
  }
}

float relu(float v) { return v > 0.0f ? v : 0.0f; }
}  // namespace

std::map<std::string, std::vector<int64_t>> qe_small_expected_shapes() {
  std::map<std::string, std::vector<int64_t>> m;
  const int64_t C = kQeConvChannels, K = kQeKernel, H = kQeGruHidden;
  m["feature_mean"] = {kQeMels};
  m["feature_std"] = {kQeMels};
  m["conv1.weight"] = {C, kQeMels, K};
  m["conv1.bias"] = {C};
  m["conv2.weight"] = {C, C, K};
  m["conv2.bias"] = {C};
  for (const char* sfx : {"_l0", "_l0_reverse"}) {
    m[std::string("gru.weight_ih") + sfx] = {3 * H, C};
    m[std::string("gru.weight_hh") + sfx] = {3 * H, H};
    m[std::string("gru.bias_ih") + sfx] = {3 * H};
    m[std::string("gru.bias_hh") + sfx] = {3 * H};
  }
  for (const char* metric : {"stoi", "sisdr"}) {
    const std::string att = std::string("att_") + metric, head = std::string("head_") + metric;
    m[att + ".proj.weight"] = {kQeAttention, kFeatures};
    m[att + ".proj.bias"] = {kQeAttention};
    m[att + ".v.weight"] = {1, kQeAttention};
    m[head + ".0.weight"] = {kQeHeadHidden, kFeatures};
    m[head + ".0.bias"] = {kQeHeadHidden};
    m[head + ".2.weight"] = {1, kQeHeadHidden};
    m[head + ".2.bias"] = {1};
  }
  return m;
}

std::map<std::string, std::string> qe_small_metadata() {
  return {{"architecture", kArchQeSmall},         {"sample_rate", std::to_string(kQeSampleRate)},
          {"n_fft", std::to_string(kQeFft)},      {"win", std::to_string(kQeWindow)},
          {"hop", std::to_string(kQeHop)},        {"n_mels", std::to_string(kQeMels)}};
}

std::map<std::string, nn::Tensor> qe_small_random_state(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::map<std::string, nn::Tensor> out;
  for (const auto& [name, shape] : qe_small_expected_shapes()) {
    nn::Tensor t;
    t.shape = shape;
    t.data.assign(static_cast<size_t>(t.numel()), 0.0f);
    out.emplace(name, std::move(t));
  }
  for (float& v : out.at("feature_std").data) v = 1.0f;
  auto uniform = [&](nn::Tensor& t, double bound) {
    std::uniform_real_distribution<double> u(-bound, bound);
    for (float& v : t.data) v = static_cast<float>(u(rng));
  };
  for (auto& [name, t] : out) {  // map order: deterministic
    if (name.rfind("gru.", 0) == 0) {
      uniform(t, 1.0 / std::sqrt(static_cast<double>(kQeGruHidden)));
    } else if (name.size() > 7 && name.compare(name.size() - 7, 7, ".weight") == 0) {
      // Kaiming-uniform with a = √5, PyTorch's default, has bound 1/√fan_in; the bias shares it.
      int64_t fan_in = t.shape[1];
      if (t.shape.size() == 3) fan_in *= t.shape[2];
      const double bound = 1.0 / std::sqrt(static_cast<double>(fan_in));
      uniform(t, bound);
      auto b = out.find(name.substr(0, name.size() - 7) + ".bias");
      if (b != out.end()) uniform(b->second, bound);
    }
  }
  return out;
}

QeSmallWeights QeSmallWeights::load(const nn::SafeTensors& st) {
  require_meta(st, "architecture", kArchQeSmall);
  require_meta(st, "sample_rate", std::to_string(kQeSampleRate));
  // Check every name and shape first, so the error names the first bad tensor in file order
  // rather than whichever layer happens to load first.
  for (const auto& [name, shape] : qe_small_expected_shapes()) st.get(name, shape);

  QeSmallWeights w;
  w.feature_mean = st.get("feature_mean").data;
  w.feature_std = st.get("feature_std").data;
  for (size_t b = 0; b < w.feature_std.size(); ++b) {
    if (!(w.feature_std[b] > 0.0f) || !std::isfinite(w.feature_std[b])) {
      throw nn::WeightError(st.path().string() + ": tensor 'feature_std' has value " +
                            std::to_string(w.feature_std[b]) + " at band " + std::to_string(b) +
                            ", expected a finite value > 0");
    }
  }
  w.conv1 = nn::Conv1d::load(st, "conv1", kQeMels, kQeConvChannels, kQeKernel, 1);
  w.conv2 = nn::Conv1d::load(st, "conv2", kQeConvChannels, kQeConvChannels, kQeKernel, 2);
  w.gru_forward = nn::Gru::load(st, "gru", kQeConvChannels, kQeGruHidden, false);
  w.gru_reverse = nn::Gru::load(st, "gru", kQeConvChannels, kQeGruHidden, true);
  w.att_stoi = nn::AttentionPooling::load(st, "att_stoi", kFeatures, kQeAttention, "v");
  w.att_sisdr = nn::AttentionPooling::load(st, "att_sisdr", kFeatures, kQeAttention, "v");
  w.head_stoi_hidden = nn::Linear::load(st, "head_stoi.0", kFeatures, kQeHeadHidden);
  w.head_stoi_out = nn::Linear::load(st, "head_stoi.2", kQeHeadHidden, 1);
  w.head_sisdr_hidden = nn::Linear::load(st, "head_sisdr.0", kFeatures, kQeHeadHidden);
  w.head_sisdr_out = nn::Linear::load(st, "head_sisdr.2", kQeHeadHidden, 1);
  return w;
}

QeSmallWeights QeSmallWeights::load(const std::filesystem::path& path) { return load(nn::SafeTensors::load(path)); }

// ---------------------------------------------------------------- QeSmall
// The 512-point real FFT of one analysis frame. Its input's 112 samples around the 400-sample
// window stay zero: a real-to-complex transform leaves its input as it is.
struct QeSmall::Fft {
  dsp::RealFft fft{kQeFft};
  Fft() { std::fill(fft.time(), fft.time() + kQeFft, 0.0f); }
};

QeSmall::QeSmall() = default;
QeSmall::~QeSmall() = default;

void QeSmall::configure(const QeSmallWeights& w, int max_samples) {
  if (max_samples < kQeMinSamples) {
    throw std::invalid_argument("QeSmall: max_samples is " + std::to_string(max_samples) + ", expected >= " +
                                std::to_string(kQeMinSamples));
  }
  w_ = &w;
  max_samples_ = max_samples;
  frames_ = 0;
  const int F = qe_mel_frames(max_samples), F2 = conv2_frames(F);

  window_.resize(kQeWindow);
  for (int n = 0; n < kQeWindow; ++n) {  // periodic Hann, as torch.hann_window(400)
    window_[static_cast<size_t>(n)] =
        static_cast<float>(0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * n / static_cast<double>(kQeWindow)));
  }
  // Each triangle covers a few bins of 257; keeping only its non-zero span makes the mel
  // projection ~10× cheaper than the dense 64 × 257 product.
  const auto fb = qe_mel_filterbank();
  band_first_.assign(kQeMels, 0);
  band_offset_.assign(kQeMels + 1, 0);
  band_weights_.clear();
  for (int b = 0; b < kQeMels; ++b) {
    const float* row = fb.data() + static_cast<size_t>(b) * kQeBins;
    int first = 0, last = -1;
    for (int k = 0; k < kQeBins; ++k) {
      if (row[k] != 0.0f) {
        if (last < 0) first = k;
        last = k;
      }
    }
    band_first_[static_cast<size_t>(b)] = first;
    band_offset_[static_cast<size_t>(b)] = static_cast<int>(band_weights_.size());
    for (int k = first; k <= last; ++k) band_weights_.push_back(row[k]);
  }
  band_offset_[kQeMels] = static_cast<int>(band_weights_.size());

  padded_.assign(static_cast<size_t>(max_samples) + kQeFft, 0.0f);
  power_.assign(kQeBins, 0.0f);
  mel_.assign(static_cast<size_t>(kQeMels) * (F + 2 * kPad), 0.0f);
  conv1_out_.assign(static_cast<size_t>(kQeConvChannels) * (F + 2 * kPad), 0.0f);
  conv2_out_.assign(static_cast<size_t>(kQeConvChannels) * F2, 0.0f);
  gru_out_.assign(static_cast<size_t>(kFeatures) * F2, 0.0f);
  pooled_.assign(kFeatures, 0.0f);
  hidden_.assign(kQeHeadHidden, 0.0f);

  fft_ = std::make_unique<Fft>();

  w.conv1.reserve(gemm_, F);
  w.conv2.reserve(gemm_, F2);
  w.head_stoi_hidden.reserve(gemm_, 1);
  w.head_stoi_out.reserve(gemm_, 1);
  w.head_sisdr_hidden.reserve(gemm_, 1);
  w.head_sisdr_out.reserve(gemm_, 1);
  gru_forward_.reserve(w.gru_forward, F2);
  gru_reverse_.reserve(w.gru_reverse, F2);
  att_stoi_.reserve(w.att_stoi, F2);
  att_sisdr_.reserve(w.att_sisdr, F2);
}

void QeSmall::log_mel(std::span<const float> x, int frames) {
  const int T = static_cast<int>(x.size());
  // Level normalisation x / (20·rms + 1e-8), folded into the copy that also reflect-pads by
  // n_fft/2 at both ends (torch.stft's center=true, pad_mode="reflect").
  double sq = 0.0;
  for (float v : x) sq += static_cast<double>(v) * v;
  const float gain = static_cast<float>(1.0 / (20.0 * std::sqrt(sq / T) + 1e-8));
  constexpr int half = kQeFft / 2;
  float* p = padded_.data();
  for (int i = 0; i < T; ++i) p[half + i] = x[static_cast<size_t>(i)] * gain;
  for (int j = 1; j <= half; ++j) {
    p[half - j] = p[half + j];
    p[half + T - 1 + j] = p[half + T - 1 - j];
  }
  // The 400-sample window sits centred in the 512-sample frame, as torch.stft pads a shorter window.
  constexpr int offset = (kQeFft - kQeWindow) / 2;
  float* fft_in = fft_->fft.time();
  const std::complex<float>* spec = fft_->fft.freq();
  const float* mean = w_->feature_mean.data();
  const float* sd = w_->feature_std.data();
  for (int t = 0; t < frames; ++t) {
    const float* frame = p + static_cast<size_t>(t) * kQeHop + offset;
    for (int n = 0; n < kQeWindow; ++n) fft_in[offset + n] = frame[n] * window_[static_cast<size_t>(n)];
    fft_->fft.forward();
    for (int k = 0; k < kQeBins; ++k) {
      power_[static_cast<size_t>(k)] = spec[k].real() * spec[k].real() + spec[k].imag() * spec[k].imag();
    }
    float* out = mel_.data() + static_cast<size_t>(t + kPad) * kQeMels;
    for (int b = 0; b < kQeMels; ++b) {
      const int first = band_first_[static_cast<size_t>(b)];
      const int begin = band_offset_[static_cast<size_t>(b)], end = band_offset_[static_cast<size_t>(b) + 1];
      float acc = 0.0f;
      for (int i = begin; i < end; ++i) acc += band_weights_[static_cast<size_t>(i)] * power_[static_cast<size_t>(first + i - begin)];
      out[b] = (std::log(acc + static_cast<float>(kQeLogFloor)) - mean[b]) / sd[b];
    }
  }
}

QualityEstimate QeSmall::process(std::span<const float> x) {
  if (!w_) throw std::logic_error("QeSmall: process() before configure()");
  if (x.size() < static_cast<size_t>(kQeMinSamples) || x.size() > static_cast<size_t>(max_samples_)) {
    throw std::invalid_argument("QeSmall: input has " + std::to_string(x.size()) + " samples, expected " +
                                std::to_string(kQeMinSamples) + " to " + std::to_string(max_samples_) +
                                " (max_samples given to configure)");
  }
  for (float v : x) {
    if (!std::isfinite(v)) {
      constexpr double nan = std::numeric_limits<double>::quiet_NaN();
      return {nan, nan};
    }
  }
  const QeSmallWeights& w = *w_;
  const int F = qe_mel_frames(static_cast<int>(x.size())), F2 = conv2_frames(F);
  frames_ = F;
  log_mel(x, F);
  // Zero the padding frames after this call's last frame: a longer earlier call left data there.
  std::fill_n(mel_.data() + static_cast<size_t>(F + kPad) * kQeMels, kPad * kQeMels, 0.0f);

  float* c1 = conv1_out_.data() + static_cast<size_t>(kPad) * kQeConvChannels;
  w.conv1.forward(mel_.data(), F + 2 * kPad, c1, gemm_);
  nn::relu_inplace(c1, static_cast<int64_t>(F) * kQeConvChannels);
  std::fill_n(c1 + static_cast<size_t>(F) * kQeConvChannels, kPad * kQeConvChannels, 0.0f);
  w.conv2.forward(conv1_out_.data(), F + 2 * kPad, conv2_out_.data(), gemm_);
  nn::relu_inplace(conv2_out_.data(), static_cast<int64_t>(F2) * kQeConvChannels);

  // Both directions start from zero state and write interleaved into one (128 × F2) map.
  gru_forward_.reset();
  gru_forward_.forward(w.gru_forward, conv2_out_.data(), F2, gru_out_.data(), kFeatures, false);
  gru_reverse_.reset();
  gru_reverse_.forward(w.gru_reverse, conv2_out_.data(), F2, gru_out_.data() + kQeGruHidden, kFeatures, true);

  auto head = [&](const nn::AttentionPooling& att, nn::AttentionPoolingState& state, const nn::Linear& l0,
                  const nn::Linear& l2) {
    state.reset();
    state.accumulate(att, gru_out_.data(), F2);
    state.result(pooled_);
    l0.forward(pooled_.data(), 1, hidden_.data(), gemm_);
    for (float& v : hidden_) v = relu(v);
    float out = 0.0f;
    l2.forward(hidden_.data(), 1, &out, gemm_);
    return static_cast<double>(out);
  };
  const double stoi_raw = head(w.att_stoi, att_stoi_, w.head_stoi_hidden, w.head_stoi_out);
  const double sisdr_raw = head(w.att_sisdr, att_sisdr_, w.head_sisdr_hidden, w.head_sisdr_out);
  QualityEstimate q;
  q.stoi = 1.0 / (1.0 + std::exp(-stoi_raw));
  q.si_sdr_db = 10.0 * sisdr_raw + 10.0;  // the head predicts (SI-SDR − 10) / 10
  return q;
}

std::span<const float> QeSmall::features() const {
  return {mel_.data() + static_cast<size_t>(kPad) * kQeMels, static_cast<size_t>(frames_) * kQeMels};
}

}  // namespace masa::quality
