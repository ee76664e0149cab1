#pragma once
// Layers of the inference engine. Feature maps are (channels × frames) column-major: one frame's
// channels are contiguous, frame t starts at data + t·channels. A layer struct holds immutable
// weights (shared by any number of streams); whatever a stream carries between calls lives in a
// separate *State / *Stream object sized once by reserve(); the calls allocate nothing after that.
//
// Weight layouts follow PyTorch (the safetensors files keep PyTorch shapes); from_torch() reorders
// them once for matrix-matrix products.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "masa/nn/gemm.hpp"
#include "masa/nn/safetensors.hpp"

namespace masa::nn {

using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>;
using Vector = Eigen::VectorXf;

// ---------------------------------------------------------------- element-wise
void relu_inplace(float* x, int64_t n);
// GLU over channels: x is (2C × T); y (C × T) = x[0:C] ⊙ σ(x[C:2C]). y may not alias x.
void glu(const float* x, int channels_out, int frames, float* y);
float sigmoid(float x);

// ---------------------------------------------------------------- Conv1d
// y[o,t] = b[o] + Σ_i Σ_k W[o,i,k] · x[i, t·S + k], no padding.
struct Conv1d {
  int in = 0, out = 0, kernel = 1, stride = 1;
  Matrix w;  // (out × kernel·in); column k·in + i holds W[:, i, k]
  Vector b;  // (out)

  // weight (out, in, K), bias (out).
  static Conv1d from_torch(const Tensor& weight, const Tensor& bias, int stride);
  static Conv1d load(const SafeTensors& st, const std::string& prefix, int in, int out, int kernel, int stride);
  int output_frames(int frames) const { return frames < kernel ? 0 : (frames - kernel) / stride + 1; }
  void reserve(Gemm& g, int max_out_frames) const { g.reserve(out, max_out_frames, static_cast<int64_t>(kernel) * in); }
  // x (in × frames) → y (out × output_frames(frames)). Frame t·S .. t·S+K−1 of x is one
  // contiguous column of K·in values, so the whole convolution is one GEMM without im2col.
  void forward(const float* x, int frames, float* y, const Gemm& g) const;
};

// Conv1d fed in arbitrary chunks; output equals forward() over the concatenated input.
class Conv1dStream {
 public:
  void reserve(const Conv1d& layer, int max_chunk_frames);
  void reset();
  // Returns the number of output frames written to y (at most max_output(chunk)).
  int process(const Conv1d& layer, const float* x, int frames, float* y);
  int max_output(const Conv1d& layer, int frames) const { return (pending_ + frames) / layer.stride + 1; }

 private:
  std::vector<float> buf_;  // pending input frames
  int pending_ = 0, capacity_ = 0;
  Gemm gemm_;
};

// ---------------------------------------------------------------- ConvTranspose1d
// y[o, t·S + k] += W[i,o,k] · x[i,t]; y = b + that; output length (T−1)·S + K.
struct ConvTranspose1d {
  int in = 0, out = 0, kernel = 1, stride = 1;
  Matrix w;  // (out × K·in) as K blocks of (out × in): block k holds W[:, :, k]ᵀ
  Vector b;

  // weight (in, out, K) — PyTorch's order for transposed convolutions —, bias (out).
  static ConvTranspose1d from_torch(const Tensor& weight, const Tensor& bias, int stride);
  static ConvTranspose1d load(const SafeTensors& st, const std::string& prefix, int in, int out, int kernel,
                              int stride);
  int output_frames(int frames) const { return frames <= 0 ? 0 : (frames - 1) * stride + kernel; }
  void reserve(Gemm& g, int max_in_frames) const { g.reserve(out, max_in_frames, in); }
  // x (in × frames) → y (out × output_frames(frames)): one GEMM per tap, written straight into
  // the strided output columns (overlap-add without a scratch matrix).
  void forward(const float* x, int frames, float* y, const Gemm& g) const;
  // Adds the taps of x into y without the bias (y must hold output_frames(frames) frames).
  void accumulate(const float* x, int frames, float* y, const Gemm& g) const;
};

// ConvTranspose1d fed in chunks: frames·S outputs are final after each chunk; the K−S frame
// overlap-add tail is carried over. flush() returns the tail at the end of the signal.
class ConvTranspose1dStream {
 public:
  void reserve(const ConvTranspose1d& layer, int max_chunk_frames);
  void reset();
  int process(const ConvTranspose1d& layer, const float* x, int frames, float* y);  // writes frames·S frames
  int flush(const ConvTranspose1d& layer, float* y);                                // writes K−S frames

 private:
  std::vector<float> acc_;  // (out × (max_chunk·S + K)) accumulator, tail at the front
  int tail_ = 0;
  bool started_ = false;
  Gemm gemm_;
};

// ---------------------------------------------------------------- Linear
struct Linear {
  int in = 0, out = 0;
  Matrix w;  // (out × in), PyTorch layout read column-major after transpose
  Vector b;
  static Linear from_torch(const Tensor& weight, const Tensor& bias);
  static Linear load(const SafeTensors& st, const std::string& prefix, int in, int out);
  // Also packs W for products of up to max_frames frames (Gemm::prepack): this Linear must stay
  // where it is while g is used with it.
  void reserve(Gemm& g, int max_frames) const {
    g.reserve(out, max_frames, in);
    g.prepack(w.data(), out, in, out, max_frames);
  }
  void forward(const float* x, int frames, float* y, const Gemm& g) const;  // y = W x + b
};

// ---------------------------------------------------------------- LSTM
// PyTorch LSTM: gates i, f, g, o stacked in rows; biases b_ih + b_hh folded at load.
struct Lstm {
  struct Direction {
    Matrix w_ih;  // (4H × in)
    Matrix w_hh;  // (4H × H)
    Vector b;     // (4H)
  };
  int input = 0, hidden = 0, layers = 1;
  bool bidirectional = false;
  std::vector<Direction> dirs;  // layer l, direction d at [l·(1+bi) + d]

  // Keys prefix.weight_ih_l{n}[_reverse], weight_hh…, bias_ih…, bias_hh….
  static Lstm load(const SafeTensors& st, const std::string& prefix, int input, int hidden, int layers,
                   bool bidirectional);
  int output_size() const { return bidirectional ? 2 * hidden : hidden; }
};

class LstmState {
 public:
  void reserve(const Lstm& lstm, int max_frames);
  void reset();  // h = c = 0
  // x (input × frames) → y (output_size × frames). Unidirectional: carries (h, c) across calls,
  // so chunked calls equal one call over the whole signal. Bidirectional: each call is a whole
  // sequence (the reverse direction starts from zero state at the end of the chunk).
  // The input projections W_ih·x of all frames are one GEMM; only W_hh·h runs per step.
  void forward(const Lstm& lstm, const float* x, int frames, float* y);

 private:
  void run_direction(const Lstm::Direction& d, int hidden, const float* x, int in, int frames, float* y, int ldy,
                     bool reverse, float* h, float* c);
  std::vector<Vector> h_, c_;
  Matrix gates_, step_, buf_a_, buf_b_;
  int max_frames_ = 0;
  Gemm gemm_;
};

// ---------------------------------------------------------------- GRU
// PyTorch GRU, gates r, z, n: n = tanh(W_in x + b_in + r ⊙ (W_hn h + b_hn)), h' = (1−z) n + z h.
struct Gru {
  int input = 0, hidden = 0;
  Matrix w_ih, w_hh;  // (3H × in), (3H × H)
  Vector b_ih, b_hh;
  // One layer: keys prefix.weight_ih_l0 … or, with reverse, the backward direction's
  // prefix.weight_ih_l0_reverse … of a bidirectional torch GRU.
  static Gru load(const SafeTensors& st, const std::string& prefix, int input, int hidden, bool reverse = false);
};

class GruState {
 public:
  void reserve(const Gru& gru, int max_frames);
  void reset();
  // x (input × frames) → y (hidden × frames, frame t at y + t·ldy; ldy 0 means hidden), carrying
  // h across calls. reverse steps from the last frame to the first, as the backward half of a
  // bidirectional GRU does after reset(); ldy = 2·hidden lets both halves write one (2H × frames) map.
  void forward(const Gru& gru, const float* x, int frames, float* y, int ldy = 0, bool reverse = false);

 private:
  Vector h_, gh_;
  Matrix gi_;
  Gemm gemm_;
};

// ---------------------------------------------------------------- attention pooling
// e_t = vᵀ tanh(W h_t + b), α = softmax_t(e), z = Σ_t α_t h_t.
struct AttentionPooling {
  int channels = 0, attention = 0;
  Matrix w;  // (A × C)
  Vector b;  // (A)
  Vector v;  // (A)
  // Keys prefix.proj.weight, prefix.proj.bias and prefix.<score>.weight (1 × A, no bias).
  static AttentionPooling load(const SafeTensors& st, const std::string& prefix, int channels, int attention,
                               const std::string& score = "score");
};

// Pools frames given in chunks with an online softmax (running maximum), so the result over
// chunks equals pooling the whole sequence at once.
class AttentionPoolingState {
 public:
  void reserve(const AttentionPooling& p, int max_chunk_frames);
  void reset();
  void accumulate(const AttentionPooling& p, const float* x, int frames);
  // z (channels); zeros before any frame.
  void result(std::span<float> z) const;

 private:
  Matrix scores_;
  Vector acc_;
  double max_ = 0.0, sum_ = 0.0;
  bool any_ = false;
  Gemm gemm_;
};

}  // namespace masa::nn
