#include "masa/nn/layers.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace masa::nn {

namespace {
using RowMajorMap = Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
using VecMap = Eigen::Map<Vector>;
using ConstVecMap = Eigen::Map<const Vector>;

void fill_bias(const Vector& b, int frames, float* y) {
  const int n = static_cast<int>(b.size());
  for (int t = 0; t < frames; ++t) std::memcpy(y + static_cast<size_t>(t) * n, b.data(), sizeof(float) * n);
}

Vector to_vector(const Tensor& t) { return ConstVecMap(t.data.data(), static_cast<Eigen::Index>(t.data.size())); }

void check_dims(const Tensor& t, size_t rank, const char* what) {
  if (t.shape.size() != rank) {
    throw WeightError(std::string(what) + ": expected a rank-" + std::to_string(rank) + " tensor, got shape " +
                      shape_to_string(t.shape));
  }
}
}  // namespace

float sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

void relu_inplace(float* x, int64_t n) {
  for (int64_t i = 0; i < n; ++i) x[i] = x[i] > 0.0f ? x[i] : 0.0f;
}

void glu(const float* x, int c, int frames, float* y) {
  for (int t = 0; t < frames; ++t) {
    const float* a = x + static_cast<size_t>(t) * 2 * c;
    const float* g = a + c;
    float* o = y + static_cast<size_t>(t) * c;
    for (int i = 0; i < c; ++i) o[i] = a[i] * sigmoid(g[i]);
  }
}

// ---------------------------------------------------------------- Conv1d
Conv1d Conv1d::from_torch(const Tensor& weight, const Tensor& bias, int stride) {
  check_dims(weight, 3, "Conv1d weight");
  Conv1d c;
  c.out = static_cast<int>(weight.shape[0]);
  c.in = static_cast<int>(weight.shape[1]);
  c.kernel = static_cast<int>(weight.shape[2]);
  c.stride = stride;
  if (stride < 1) throw std::invalid_argument("Conv1d: stride must be >= 1");
  if (bias.numel() != c.out) throw WeightError("Conv1d bias: expected " + std::to_string(c.out) + " values");
  c.w.resize(c.out, static_cast<Eigen::Index>(c.kernel) * c.in);
  for (int o = 0; o < c.out; ++o)
    for (int i = 0; i < c.in; ++i)
      for (int k = 0; k < c.kernel; ++k)
        c.w(o, k * c.in + i) = weight.data[(static_cast<size_t>(o) * c.in + i) * c.kernel + k];
  c.b = to_vector(bias);
  return c;
}

Conv1d Conv1d::load(const SafeTensors& st, const std::string& prefix, int in, int out, int kernel, int stride) {
  return from_torch(st.get(prefix + ".weight", {out, in, kernel}), st.get(prefix + ".bias", {out}), stride);
}

void Conv1d::forward(const float* x, int frames, float* y, const Gemm& g) const {
  const int n = output_frames(frames);
  if (n <= 0) return;
  fill_bias(b, n, y);
  g.run(out, n, static_cast<int64_t>(kernel) * in, w.data(), out, x, static_cast<int64_t>(stride) * in, y, out);
}

void Conv1dStream::reserve(const Conv1d& layer, int max_chunk_frames) {
  capacity_ = layer.kernel + max_chunk_frames;
  buf_.assign(static_cast<size_t>(capacity_) * layer.in, 0.0f);
  layer.reserve(gemm_, capacity_ / layer.stride + 1);
  pending_ = 0;
}

void Conv1dStream::reset() { pending_ = 0; }

int Conv1dStream::process(const Conv1d& layer, const float* x, int frames, float* y) {
  if (pending_ + frames > capacity_) throw std::logic_error("Conv1dStream: chunk larger than reserved");
  std::memcpy(buf_.data() + static_cast<size_t>(pending_) * layer.in, x, sizeof(float) * frames * layer.in);
  pending_ += frames;
  const int n = layer.output_frames(pending_);
  if (n == 0) return 0;
  layer.forward(buf_.data(), pending_, y, gemm_);
  const int consumed = n * layer.stride;
  pending_ -= consumed;
  std::memmove(buf_.data(), buf_.data() + static_cast<size_t>(consumed) * layer.in,
               sizeof(float) * pending_ * layer.in);
  return n;
}

// ---------------------------------------------------------------- ConvTranspose1d
ConvTranspose1d ConvTranspose1d::from_torch(const Tensor& weight, const Tensor& bias, int stride) {
  check_dims(weight, 3, "ConvTranspose1d weight");
  ConvTranspose1d c;
  c.in = static_cast<int>(weight.shape[0]);
  c.out = static_cast<int>(weight.shape[1]);
  c.kernel = static_cast<int>(weight.shape[2]);
  c.stride = stride;
  if (stride < 1) throw std::invalid_argument("ConvTranspose1d: stride must be >= 1");
  if (bias.numel() != c.out) throw WeightError("ConvTranspose1d bias: expected " + std::to_string(c.out) + " values");
  c.w.resize(c.out, static_cast<Eigen::Index>(c.kernel) * c.in);
  for (int i = 0; i < c.in; ++i)
    for (int o = 0; o < c.out; ++o)
      for (int k = 0; k < c.kernel; ++k)
        c.w(o, k * c.in + i) = weight.data[(static_cast<size_t>(i) * c.out + o) * c.kernel + k];
  c.b = to_vector(bias);
  return c;
}

ConvTranspose1d ConvTranspose1d::load(const SafeTensors& st, const std::string& prefix, int in, int out, int kernel,
                                      int stride) {
  return from_torch(st.get(prefix + ".weight", {in, out, kernel}), st.get(prefix + ".bias", {out}), stride);
}

void ConvTranspose1d::accumulate(const float* x, int frames, float* y, const Gemm& g) const {
  for (int k = 0; k < kernel; ++k) {
    g.run(out, frames, in, w.data() + static_cast<size_t>(k) * in * out, out, x, in, y + static_cast<size_t>(k) * out,
          static_cast<int64_t>(stride) * out);
  }
}

void ConvTranspose1d::forward(const float* x, int frames, float* y, const Gemm& g) const {
  const int n = output_frames(frames);
  if (n <= 0) return;
  fill_bias(b, n, y);
  accumulate(x, frames, y, g);
}

void ConvTranspose1dStream::reserve(const ConvTranspose1d& layer, int max_chunk_frames) {
  if (layer.kernel < layer.stride) throw std::invalid_argument("ConvTranspose1dStream: needs kernel >= stride");
  acc_.assign(static_cast<size_t>(max_chunk_frames * layer.stride + layer.kernel) * layer.out, 0.0f);
  layer.reserve(gemm_, max_chunk_frames);
  reset();
}

void ConvTranspose1dStream::reset() {
  std::fill(acc_.begin(), acc_.end(), 0.0f);
  tail_ = 0;
}

int ConvTranspose1dStream::process(const ConvTranspose1d& layer, const float* x, int frames, float* y) {
  if (frames <= 0) return 0;
  const int o = layer.out, S = layer.stride, K = layer.kernel;
  const size_t total = static_cast<size_t>((frames - 1) * S + K);
  if (total * o > acc_.size()) throw std::logic_error("ConvTranspose1dStream: chunk larger than reserved");
  const size_t keep = static_cast<size_t>(K - S);
  std::fill(acc_.begin() + static_cast<std::ptrdiff_t>(keep * o), acc_.begin() + static_cast<std::ptrdiff_t>(total * o),
            0.0f);
  layer.accumulate(x, frames, acc_.data(), gemm_);
  const int ready = frames * S;
  for (int t = 0; t < ready; ++t) {
    const float* a = acc_.data() + static_cast<size_t>(t) * o;
    float* dst = y + static_cast<size_t>(t) * o;
    for (int c = 0; c < o; ++c) dst[c] = a[c] + layer.b[c];
  }
  std::memmove(acc_.data(), acc_.data() + static_cast<size_t>(ready) * o, sizeof(float) * keep * o);
  tail_ = static_cast<int>(keep);
  return ready;
}

int ConvTranspose1dStream::flush(const ConvTranspose1d& layer, float* y) {
  const int o = layer.out, keep = layer.kernel - layer.stride;
  for (int t = 0; t < keep; ++t)
    for (int c = 0; c < o; ++c) y[static_cast<size_t>(t) * o + c] = acc_[static_cast<size_t>(t) * o + c] + layer.b[c];
  reset();
  return keep;
}

// ---------------------------------------------------------------- Linear
Linear Linear::from_torch(const Tensor& weight, const Tensor& bias) {
  check_dims(weight, 2, "Linear weight");
  Linear l;
  l.out = static_cast<int>(weight.shape[0]);
  l.in = static_cast<int>(weight.shape[1]);
  l.w = RowMajorMap(weight.data.data(), l.out, l.in);
  if (bias.numel() != l.out) throw WeightError("Linear bias: expected " + std::to_string(l.out) + " values");
  l.b = to_vector(bias);
  return l;
}

Linear Linear::load(const SafeTensors& st, const std::string& prefix, int in, int out) {
  return from_torch(st.get(prefix + ".weight", {out, in}), st.get(prefix + ".bias", {out}));
}

void Linear::forward(const float* x, int frames, float* y, const Gemm& g) const {
  fill_bias(b, frames, y);
  g.run(out, frames, in, w.data(), out, x, in, y, out);
}

// ---------------------------------------------------------------- LSTM
Lstm Lstm::load(const SafeTensors& st, const std::string& prefix, int input, int hidden, int layers, bool bidirectional) {
  Lstm l;
  l.input = input;
  l.hidden = hidden;
  l.layers = layers;
  l.bidirectional = bidirectional;
  const int64_t g = 4LL * hidden;
  for (int n = 0; n < layers; ++n) {
    const int in = n == 0 ? input : (bidirectional ? 2 * hidden : hidden);
    for (int d = 0; d < (bidirectional ? 2 : 1); ++d) {
      const std::string sfx = "_l" + std::to_string(n) + (d ? "_reverse" : "");
      Direction dir;
      dir.w_ih = RowMajorMap(st.get(prefix + ".weight_ih" + sfx, {g, in}).data.data(), g, in);
      dir.w_hh = RowMajorMap(st.get(prefix + ".weight_hh" + sfx, {g, hidden}).data.data(), g, hidden);
      dir.b = to_vector(st.get(prefix + ".bias_ih" + sfx, {g})) + to_vector(st.get(prefix + ".bias_hh" + sfx, {g}));
      l.dirs.push_back(std::move(dir));
    }
  }
  return l;
}

void LstmState::reserve(const Lstm& lstm, int max_frames) {
  const int H = lstm.hidden, nd = lstm.bidirectional ? 2 : 1;
  h_.assign(static_cast<size_t>(lstm.layers * nd), Vector::Zero(H));
  c_.assign(static_cast<size_t>(lstm.layers * nd), Vector::Zero(H));
  gates_.resize(4 * H, max_frames);
  step_.resize(4 * H, 1);
  buf_a_.resize(lstm.output_size(), max_frames);
  buf_b_.resize(lstm.output_size(), max_frames);
  max_frames_ = max_frames;
  for (int n = 0; n < lstm.layers; ++n) {
    const int in = n == 0 ? lstm.input : lstm.output_size();
    gemm_.reserve(4 * H, max_frames, in);
    for (int d = 0; d < nd; ++d) {
      const auto& w = lstm.dirs[static_cast<size_t>(n * nd + d)].w_ih;
      gemm_.prepack(w.data(), 4 * H, in, 4 * H, max_frames);
    }
  }
}

void LstmState::reset() {
  for (auto& v : h_) v.setZero();
  for (auto& v : c_) v.setZero();
}

void LstmState::run_direction(const Lstm::Direction& d, int H, const float* x, int in, int frames, float* y, int ldy,
                              bool reverse, float* h, float* c) {
  fill_bias(d.b, frames, gates_.data());
  gemm_.run(4 * H, frames, in, d.w_ih.data(), 4 * H, x, in, gates_.data(), 4 * H);
  VecMap hv(h, H);
  VecMap z(step_.data(), 4 * H);
  for (int s = 0; s < frames; ++s) {
    const int t = reverse ? frames - 1 - s : s;
    z = gates_.col(t);
    gemv_accumulate(4 * H, H, d.w_hh.data(), 4 * H, hv.data(), z.data());
    const float* zi = z.data();
    for (int j = 0; j < H; ++j) {
      const float ig = sigmoid(zi[j]), fg = sigmoid(zi[H + j]), gg = std::tanh(zi[2 * H + j]),
                  og = sigmoid(zi[3 * H + j]);
      c[j] = fg * c[j] + ig * gg;
      h[j] = og * std::tanh(c[j]);
    }
    std::memcpy(y + static_cast<size_t>(t) * ldy, h, sizeof(float) * H);
  }
}

void LstmState::forward(const Lstm& lstm, const float* x, int frames, float* y) {
  if (frames > max_frames_) throw std::logic_error("LstmState: more frames than reserved");
  const int H = lstm.hidden, nd = lstm.bidirectional ? 2 : 1, out = lstm.output_size();
  const float* in_ptr = x;
  int in = lstm.input;
  for (int n = 0; n < lstm.layers; ++n) {
    float* dst = n == lstm.layers - 1 ? y : (n % 2 == 0 ? buf_a_.data() : buf_b_.data());
    for (int d = 0; d < nd; ++d) {
      const size_t idx = static_cast<size_t>(n * nd + d);
      if (d == 1) {  // a bidirectional call is a whole sequence
        h_[idx].setZero();
        c_[idx].setZero();
      }
      run_direction(lstm.dirs[idx], H, in_ptr, in, frames, dst + d * H, out, d == 1, h_[idx].data(), c_[idx].data());
    }
    if (lstm.bidirectional) {  // and so is the forward direction
      h_[static_cast<size_t>(n * nd)].setZero();
      c_[static_cast<size_t>(n * nd)].setZero();
    }
    in_ptr = dst;
    in = out;
  }
}

// ---------------------------------------------------------------- GRU
Gru Gru::load(const SafeTensors& st, const std::string& prefix, int input, int hidden, bool reverse) {
  Gru g;
  g.input = input;
  g.hidden = hidden;
  const int64_t r = 3LL * hidden;
  const std::string sfx = reverse ? "_l0_reverse" : "_l0";
  g.w_ih = RowMajorMap(st.get(prefix + ".weight_ih" + sfx, {r, input}).data.data(), r, input);
  g.w_hh = RowMajorMap(st.get(prefix + ".weight_hh" + sfx, {r, hidden}).data.data(), r, hidden);
  g.b_ih = to_vector(st.get(prefix + ".bias_ih" + sfx, {r}));
  g.b_hh = to_vector(st.get(prefix + ".bias_hh" + sfx, {r}));
  return g;
}

void GruState::reserve(const Gru& gru, int max_frames) {
  h_ = Vector::Zero(gru.hidden);
  gh_ = Vector::Zero(3 * gru.hidden);
  gi_.resize(3 * gru.hidden, max_frames);
  gemm_.reserve(3 * gru.hidden, max_frames, gru.input);
}

void GruState::reset() { h_.setZero(); }

void GruState::forward(const Gru& gru, const float* x, int frames, float* y, int ldy, bool reverse) {
  if (frames > gi_.cols()) throw std::logic_error("GruState: more frames than reserved");
  const int H = gru.hidden;
  if (ldy == 0) ldy = H;
  fill_bias(gru.b_ih, frames, gi_.data());
  gemm_.run(3 * H, frames, gru.input, gru.w_ih.data(), 3 * H, x, gru.input, gi_.data(), 3 * H);
  for (int step = 0; step < frames; ++step) {
    const int t = reverse ? frames - 1 - step : step;
    gh_ = gru.b_hh;
    gemv_accumulate(3 * H, H, gru.w_hh.data(), 3 * H, h_.data(), gh_.data());
    const float* gi = gi_.data() + static_cast<size_t>(t) * 3 * H;
    for (int j = 0; j < H; ++j) {
      const float r = sigmoid(gi[j] + gh_[j]), z = sigmoid(gi[H + j] + gh_[H + j]);
      const float n = std::tanh(gi[2 * H + j] + r * gh_[2 * H + j]);
      h_[j] = (1.0f - z) * n + z * h_[j];
    }
    std::memcpy(y + static_cast<size_t>(t) * ldy, h_.data(), sizeof(float) * H);
  }
}

// ---------------------------------------------------------------- attention pooling
AttentionPooling AttentionPooling::load(const SafeTensors& st, const std::string& prefix, int channels, int attention,
                                        const std::string& score) {
  AttentionPooling p;
  p.channels = channels;
  p.attention = attention;
  p.w = RowMajorMap(st.get(prefix + ".proj.weight", {attention, channels}).data.data(), attention, channels);
  p.b = to_vector(st.get(prefix + ".proj.bias", {attention}));
  p.v = to_vector(st.get(prefix + "." + score + ".weight", {1, attention}));
  return p;
}

void AttentionPoolingState::reserve(const AttentionPooling& p, int max_chunk_frames) {
  scores_.resize(p.attention, max_chunk_frames);
  acc_ = Vector::Zero(p.channels);
  gemm_.reserve(p.attention, max_chunk_frames, p.channels);
  reset();
}

void AttentionPoolingState::reset() {
  acc_.setZero();
  max_ = 0.0;
  sum_ = 0.0;
  any_ = false;
}

void AttentionPoolingState::accumulate(const AttentionPooling& p, const float* x, int frames) {
  if (frames > scores_.cols()) throw std::logic_error("AttentionPoolingState: chunk larger than reserved");
  fill_bias(p.b, frames, scores_.data());
  gemm_.run(p.attention, frames, p.channels, p.w.data(), p.attention, x, p.channels, scores_.data(), p.attention);
  for (int t = 0; t < frames; ++t) {
    auto s = scores_.col(t);
    s = s.array().tanh();
    const double e = static_cast<double>(p.v.dot(s));
    if (!any_ || e > max_) {
      const double scale = any_ ? std::exp(max_ - e) : 0.0;
      sum_ *= scale;
      acc_ *= static_cast<float>(scale);
      max_ = e;
      any_ = true;
    }
    const double w = std::exp(e - max_);
    sum_ += w;
    acc_ += static_cast<float>(w) * ConstVecMap(x + static_cast<size_t>(t) * p.channels, p.channels);
  }
}

void AttentionPoolingState::result(std::span<float> z) const {
  for (int i = 0; i < acc_.size(); ++i) z[static_cast<size_t>(i)] = any_ ? static_cast<float>(acc_[i] / sum_) : 0.0f;
}

}  // namespace masa::nn
