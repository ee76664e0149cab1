#include "masa/enhancement/lstm_mask.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

namespace masa::enhancement {

void LstmMaskConfig::validate() const {
  auto bad = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument("LstmMask " + field + ": " + why);
  };
  if (n_fft < 16 || n_fft > 8192 || (n_fft & (n_fft - 1)) != 0) bad("n_fft", "must be a power of two in [16, 8192]");
  if (hidden < 1 || hidden > 4096) bad("hidden", "must be in [1, 4096]");
  if (layers < 1 || layers > 8) bad("layers", "must be in [1, 8]");
  if (inputs != 1 && inputs != 2) bad("inputs", "must be 1 (lstmmask) or 2 (lstmmaskmix)");
  if (gains != 1 && gains != 2) bad("gains", "must be 1 (target) or 2 (target and interference)");
  if (gains == 2 && inputs != 2) bad("gains", "2 needs the interference input (inputs = 2)");
  if (sample_rate < 1000 || sample_rate > 192000) bad("sample_rate", "must be in [1000, 192000]");
  if (!(mean_time_s > 0.0) || !std::isfinite(mean_time_s)) bad("mean_time_s", "must be a positive number");
  if (!(max_gain >= 1.0 && max_gain <= 1000.0)) bad("max_gain", "must be in [1, 1000]");
  if (!(initial_gain > 0.0 && initial_gain < max_gain)) bad("initial_gain", "must be in (0, max_gain)");
}

double LstmMaskConfig::initial_bias() const {
  const double p = initial_gain / max_gain;
  return std::log(p / (1.0 - p));
}

double LstmMaskConfig::mean_decay() const {
  return std::exp(-static_cast<double>(hop()) / (static_cast<double>(sample_rate) * mean_time_s));
}

namespace {
std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}
}  // namespace

std::map<std::string, std::string> LstmMaskConfig::to_metadata() const {
  return {{"architecture", arch()},
          {"n_fft", std::to_string(n_fft)},
          {"hidden", std::to_string(hidden)},
          {"layers", std::to_string(layers)},
          {"inputs", std::to_string(inputs)},
          {"gains", std::to_string(gains)},
          {"sample_rate", std::to_string(sample_rate)},
          {"mean_time_s", num(mean_time_s)},
          {"max_gain", num(max_gain)},
          {"initial_gain", num(initial_gain)}};
}

LstmMaskConfig LstmMaskConfig::from_metadata(const nn::SafeTensors& st) {
  auto integer = [&](const char* key) { return st.meta_int(key); };
  auto real = [&](const char* key) { return st.meta_real(key); };
  LstmMaskConfig c;
  c.n_fft = integer("n_fft");
  c.hidden = integer("hidden");
  c.layers = integer("layers");
  c.inputs = integer("inputs");
  if (st.metadata().count("gains")) c.gains = integer("gains");  // files from before it: one gain
  c.sample_rate = integer("sample_rate");
  c.mean_time_s = real("mean_time_s");
  c.max_gain = real("max_gain");
  if (st.metadata().count("initial_gain")) c.initial_gain = real("initial_gain");
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    throw nn::WeightError(st.path().string() + ": " + e.what());
  }
  const std::string& arch = st.meta("architecture");
  if (arch != c.arch()) {
    throw nn::WeightError(st.path().string() + ": architecture '" + arch + "' does not match inputs = " +
                          std::to_string(c.inputs) + " (expected '" + c.arch() + "')");
  }
  return c;
}

LstmMaskWeights LstmMaskWeights::load(const nn::SafeTensors& st) {
  LstmMaskWeights w;
  w.config = LstmMaskConfig::from_metadata(st);
  const auto& c = w.config;
  w.input = nn::Linear::load(st, "input", c.inputs * c.bins(), c.hidden);
  w.lstm = nn::Lstm::load(st, "lstm", c.hidden, c.hidden, c.layers, false);
  w.output = nn::Linear::load(st, "output", c.hidden, c.gains * c.bins());
  return w;
}

std::map<std::string, nn::Tensor> lstm_mask_random_state(const LstmMaskConfig& c, uint64_t seed) {
  c.validate();
  std::mt19937_64 rng(seed);
  std::map<std::string, nn::Tensor> out;
  auto make = [&](const std::string& name, std::vector<int64_t> shape, double bound) {
    nn::Tensor t;
    t.shape = shape;
    int64_t n = 1;
    for (auto s : shape) n *= s;
    t.data.resize(static_cast<size_t>(n));
    std::uniform_real_distribution<double> u(-bound, bound);
    for (auto& v : t.data) v = static_cast<float>(u(rng));
    out.emplace(name, std::move(t));
  };
  const int in = c.inputs * c.bins(), h = c.hidden, g = 4 * c.hidden;
  make("input.weight", {h, in}, 1.0 / std::sqrt(in));
  make("input.bias", {h}, 1.0 / std::sqrt(in));
  const double lb = 1.0 / std::sqrt(h);
  for (int l = 0; l < c.layers; ++l) {
    const std::string k = std::to_string(l);
    make("lstm.weight_ih_l" + k, {g, h}, lb);
    make("lstm.weight_hh_l" + k, {g, h}, lb);
    make("lstm.bias_ih_l" + k, {g}, lb);
    make("lstm.bias_hh_l" + k, {g}, lb);
  }
  make("output.weight", {c.gains * c.bins(), h}, lb);
  make("output.bias", {c.gains * c.bins()}, 0.0);
  for (auto& v : out.at("output.bias").data) v = static_cast<float>(c.initial_bias());
  return out;
}

LstmMask::LstmMask() = default;
LstmMask::~LstmMask() = default;
LstmMask::LstmMask(LstmMask&&) noexcept = default;
LstmMask& LstmMask::operator=(LstmMask&&) noexcept = default;

const LstmMaskConfig& LstmMask::config() const { return w_->config; }

void LstmMask::configure(const LstmMaskWeights& w, int max_chunk) {
  if (max_chunk < 1) throw std::invalid_argument("LstmMask: max_chunk must be >= 1");
  w_ = &w;
  const auto& c = w.config;
  const auto n = static_cast<size_t>(c.n_fft), bins = static_cast<size_t>(c.bins());
  fft_ = std::make_unique<dsp::RealFft>(n);
  decay_ = c.mean_decay();
  // Periodic sqrt-Hann: its square sums to one at half overlap, so analysis and synthesis
  // windows together reconstruct the input exactly.
  window_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    window_[i] = static_cast<float>(std::sqrt(0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(i) /
                                                                     static_cast<double>(n))));
  }
  frame_t_.assign(n, 0.0f);
  frame_i_.assign(n, 0.0f);
  features_.assign(static_cast<size_t>(c.inputs) * bins, 0.0f);
  hidden_in_.assign(static_cast<size_t>(c.hidden), 0.0f);
  hidden_out_.assign(static_cast<size_t>(c.hidden), 0.0f);
  gains_.assign(static_cast<size_t>(c.gains) * bins, 0.0f);
  spec_t_.assign(bins, {});
  spec_i_.assign(c.gains == 2 ? bins : 0, {});
  ola_.assign(n, 0.0f);
  // Output ring: latency() samples of lead plus one hop produced at a time.
  ready_.assign(static_cast<size_t>(c.latency() + c.hop() + 1), 0.0f);
  w.input.reserve(gemm_, 1);
  w.output.reserve(gemm_, 1);
  lstm_.reserve(w.lstm, 1);
  reset();
}

void LstmMask::reset() {
  std::fill(frame_t_.begin(), frame_t_.end(), 0.0f);
  std::fill(frame_i_.begin(), frame_i_.end(), 0.0f);
  std::fill(ola_.begin(), ola_.end(), 0.0f);
  std::fill(ready_.begin(), ready_.end(), 0.0f);
  lstm_.reset();
  fill_ = 0;
  // The ring starts with latency() zeros: the stream's first output samples precede its input.
  ready_pos_ = 0;
  ready_count_ = w_ ? w_->config.latency() : 0;
  mean_ = 0.0;
  started_ = false;
  frames_ = 0;
}

void LstmMask::process(std::span<const float> target, std::span<const float> interference, std::span<float> out,
                       float dry) {
  const auto& c = w_->config;
  const int hop = c.hop(), lead = c.n_fft - hop;
  const size_t cap = ready_.size();
  for (size_t i = 0; i < target.size(); ++i) {
    frame_t_[static_cast<size_t>(lead + fill_)] = target[i];
    if (c.inputs == 2) frame_i_[static_cast<size_t>(lead + fill_)] = interference[i];
    if (++fill_ == hop) {
      run_frame(dry);
      fill_ = 0;
    }
    out[i] = ready_[static_cast<size_t>(ready_pos_)];
    ready_pos_ = static_cast<int>((static_cast<size_t>(ready_pos_) + 1) % cap);
    --ready_count_;
  }
}

void LstmMask::run_frame(float dry) {
  const auto& c = w_->config;
  const auto& w = *w_;
  const int n = c.n_fft, hop = c.hop(), bins = c.bins();
  float* t = fft_->time();
  const std::complex<float>* f = fft_->freq();
  // Target spectrum and log power.
  for (int k = 0; k < n; ++k) t[k] = frame_t_[static_cast<size_t>(k)] * window_[static_cast<size_t>(k)];
  fft_->forward();
  double frame_mean = 0.0;
  for (int b = 0; b < bins; ++b) {
    spec_t_[static_cast<size_t>(b)] = f[b];
    const float lp = std::log(std::norm(f[b]) + kLstmMaskLogFloor);
    features_[static_cast<size_t>(b)] = lp;
    frame_mean += lp;
  }
  frame_mean /= bins;
  if (!started_) {
    mean_ = frame_mean;
    started_ = true;
  } else {
    mean_ = decay_ * mean_ + (1.0 - decay_) * frame_mean;
  }
  if (c.inputs == 2) {
    for (int k = 0; k < n; ++k) t[k] = frame_i_[static_cast<size_t>(k)] * window_[static_cast<size_t>(k)];
    fft_->forward();
    for (int b = 0; b < bins; ++b) {
      features_[static_cast<size_t>(bins + b)] = std::log(std::norm(f[b]) + kLstmMaskLogFloor);
      if (c.gains == 2) spec_i_[static_cast<size_t>(b)] = f[b];
    }
  }
  const auto m = static_cast<float>(mean_);
  for (auto& v : features_) v -= m;
  // Linear → ReLU → LSTM (one step, state carried) → Linear → σ.
  w.input.forward(features_.data(), 1, hidden_in_.data(), gemm_);
  nn::relu_inplace(hidden_in_.data(), c.hidden);
  lstm_.forward(w.lstm, hidden_in_.data(), 1, hidden_out_.data());
  w.output.forward(hidden_out_.data(), 1, gains_.data(), gemm_);
  // Masked spectrum back to time, synthesis window and 1/n (FFTW's inverse is unscaled).
  std::complex<float>* y = fft_->freq();
  const auto max_gain = static_cast<float>(c.max_gain);
  for (int b = 0; b < bins; ++b) {
    const float g = dry + (1.0f - dry) * max_gain * nn::sigmoid(gains_[static_cast<size_t>(b)]);
    y[b] = g * spec_t_[static_cast<size_t>(b)];
  }
  if (c.gains == 2) {
    for (int b = 0; b < bins; ++b) {
      const float g = (1.0f - dry) * max_gain * nn::sigmoid(gains_[static_cast<size_t>(bins + b)]);
      y[b] += g * spec_i_[static_cast<size_t>(b)];
    }
  }
  fft_->inverse();
  const float scale = 1.0f / static_cast<float>(n);
  for (int k = 0; k < n; ++k) ola_[static_cast<size_t>(k)] += t[k] * window_[static_cast<size_t>(k)] * scale;
  // The first hop of the overlap-add is final. Frame 0 covers hop samples before the stream's
  // start: its final part precedes the stream and is not output.
  if (frames_ > 0) {
    const size_t cap = ready_.size();
    size_t wpos = (static_cast<size_t>(ready_pos_) + static_cast<size_t>(ready_count_)) % cap;
    for (int k = 0; k < hop; ++k) {
      ready_[wpos] = ola_[static_cast<size_t>(k)];
      wpos = (wpos + 1) % cap;
    }
    ready_count_ += hop;
  }
  ++frames_;
  std::copy(ola_.begin() + hop, ola_.end(), ola_.begin());
  std::fill(ola_.end() - hop, ola_.end(), 0.0f);
  std::copy(frame_t_.begin() + hop, frame_t_.end(), frame_t_.begin());
  if (c.inputs == 2) std::copy(frame_i_.begin() + hop, frame_i_.end(), frame_i_.begin());
}

}  // namespace masa::enhancement
