// Each layer against a direct transcription of PyTorch's definition, and chunked (streaming)
// calls against one call over the whole signal.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "masa/nn/layers.hpp"

using namespace masa::nn;

namespace {
std::mt19937 rng(1234);

Tensor rand_tensor(std::vector<int64_t> shape, float scale = 0.5f) {
  Tensor t;
  t.shape = std::move(shape);
  t.data.resize(static_cast<size_t>(t.numel()));
  std::uniform_real_distribution<float> u(-scale, scale);
  for (auto& v : t.data) v = u(rng);
  return t;
}

std::vector<float> rand_vec(size_t n) { return rand_tensor({static_cast<int64_t>(n)}, 1.0f).data; }

double max_abs_diff(const float* a, const float* b, size_t n) {
  double m = 0;
  for (size_t i = 0; i < n; ++i) m = std::max(m, std::abs(static_cast<double>(a[i]) - b[i]));
  return m;
}

double sig(double x) { return 1.0 / (1.0 + std::exp(-x)); }

// Random chunk lengths in [1, max] that add up to total.
std::vector<int> chunks(int total, int max) {
  std::vector<int> r;
  std::uniform_int_distribution<int> u(1, max);
  while (total > 0) {
    const int n = std::min(total, u(rng));
    r.push_back(n);
    total -= n;
  }
  return r;
}
}  // namespace

TEST(Layers, Conv1dMatchesDefinition) {
  const int in = 3, out = 5, K = 8, S = 4, T = 61;
  Tensor w = rand_tensor({out, in, K}), b = rand_tensor({out});
  Conv1d c = Conv1d::from_torch(w, b, S);
  auto x = rand_vec(static_cast<size_t>(in) * T);
  const int n = c.output_frames(T);
  ASSERT_EQ(n, (T - K) / S + 1);
  Gemm g;
  c.reserve(g, n);
  std::vector<float> y(static_cast<size_t>(out) * n);
  c.forward(x.data(), T, y.data(), g);
  for (int t = 0; t < n; ++t)
    for (int o = 0; o < out; ++o) {
      double s = b.data[o];
      for (int i = 0; i < in; ++i)
        for (int k = 0; k < K; ++k) s += w.data[(o * in + i) * K + k] * x[static_cast<size_t>(t * S + k) * in + i];
      EXPECT_NEAR(y[static_cast<size_t>(t) * out + o], s, 1e-5);
    }
}

TEST(Layers, Conv1dStreamingEqualsWholeSignal) {
  const int in = 4, out = 6, K = 8, S = 4, T = 1000;
  Conv1d c = Conv1d::from_torch(rand_tensor({out, in, K}), rand_tensor({out}), S);
  auto x = rand_vec(static_cast<size_t>(in) * T);
  Gemm g;
  const int n = c.output_frames(T);
  c.reserve(g, n);
  std::vector<float> whole(static_cast<size_t>(out) * n);
  c.forward(x.data(), T, whole.data(), g);
  Conv1dStream s;
  s.reserve(c, 37);
  std::vector<float> streamed;
  std::vector<float> y(static_cast<size_t>(out) * 64);
  int pos = 0;
  for (int len : chunks(T, 37)) {
    const int got = s.process(c, x.data() + static_cast<size_t>(pos) * in, len, y.data());
    streamed.insert(streamed.end(), y.begin(), y.begin() + got * out);
    pos += len;
  }
  ASSERT_EQ(streamed.size(), whole.size());
  EXPECT_LT(max_abs_diff(streamed.data(), whole.data(), whole.size()), 1e-5);
}

TEST(Layers, ConvTranspose1dMatchesDefinition) {
  const int in = 4, out = 3, K = 8, S = 4, T = 17;
  Tensor w = rand_tensor({in, out, K}), b = rand_tensor({out});
  ConvTranspose1d c = ConvTranspose1d::from_torch(w, b, S);
  auto x = rand_vec(static_cast<size_t>(in) * T);
  const int n = c.output_frames(T);
  ASSERT_EQ(n, (T - 1) * S + K);
  Gemm g;
  c.reserve(g, T);
  std::vector<float> y(static_cast<size_t>(out) * n);
  c.forward(x.data(), T, y.data(), g);
  std::vector<double> ref(static_cast<size_t>(out) * n);
  for (int t = 0; t < n; ++t)
    for (int o = 0; o < out; ++o) ref[static_cast<size_t>(t) * out + o] = b.data[o];
  for (int t = 0; t < T; ++t)
    for (int i = 0; i < in; ++i)
      for (int o = 0; o < out; ++o)
        for (int k = 0; k < K; ++k)
          ref[static_cast<size_t>(t * S + k) * out + o] += w.data[(i * out + o) * K + k] * x[static_cast<size_t>(t) * in + i];
  for (size_t k = 0; k < ref.size(); ++k) EXPECT_NEAR(y[k], ref[k], 1e-5);
}

TEST(Layers, ConvTranspose1dStreamingEqualsWholeSignal) {
  const int in = 5, out = 2, K = 8, S = 4, T = 300;
  ConvTranspose1d c = ConvTranspose1d::from_torch(rand_tensor({in, out, K}), rand_tensor({out}), S);
  auto x = rand_vec(static_cast<size_t>(in) * T);
  Gemm g;
  c.reserve(g, T);
  std::vector<float> whole(static_cast<size_t>(out) * c.output_frames(T));
  c.forward(x.data(), T, whole.data(), g);
  ConvTranspose1dStream s;
  s.reserve(c, 23);
  std::vector<float> streamed, y(static_cast<size_t>(out) * (23 * S + K));
  int pos = 0;
  for (int len : chunks(T, 23)) {
    const int got = s.process(c, x.data() + static_cast<size_t>(pos) * in, len, y.data());
    streamed.insert(streamed.end(), y.begin(), y.begin() + got * out);
    pos += len;
  }
  const int tail = s.flush(c, y.data());
  streamed.insert(streamed.end(), y.begin(), y.begin() + tail * out);
  ASSERT_EQ(streamed.size(), whole.size());
  EXPECT_LT(max_abs_diff(streamed.data(), whole.data(), whole.size()), 1e-5);
}

TEST(Layers, LinearGluReluMatchDefinition) {
  const int in = 7, out = 6, T = 5;
  Tensor w = rand_tensor({out, in}), b = rand_tensor({out});
  Linear l = Linear::from_torch(w, b);
  auto x = rand_vec(static_cast<size_t>(in) * T);
  Gemm g;
  l.reserve(g, T);
  std::vector<float> y(static_cast<size_t>(out) * T);
  l.forward(x.data(), T, y.data(), g);
  for (int t = 0; t < T; ++t)
    for (int o = 0; o < out; ++o) {
      double s = b.data[o];
      for (int i = 0; i < in; ++i) s += w.data[o * in + i] * x[static_cast<size_t>(t) * in + i];
      EXPECT_NEAR(y[static_cast<size_t>(t) * out + o], s, 1e-5);
    }
  std::vector<float> gl(static_cast<size_t>(out / 2) * T);
  glu(y.data(), out / 2, T, gl.data());
  for (int t = 0; t < T; ++t)
    for (int c = 0; c < out / 2; ++c) {
      const double a = y[static_cast<size_t>(t) * out + c], gate = y[static_cast<size_t>(t) * out + out / 2 + c];
      EXPECT_NEAR(gl[static_cast<size_t>(t) * (out / 2) + c], a * sig(gate), 1e-6);
    }
  relu_inplace(y.data(), static_cast<int64_t>(y.size()));
  for (float v : y) EXPECT_GE(v, 0.0f);
}

namespace {
// PyTorch's LSTM equations, one direction, double precision.
void ref_lstm_dir(const Tensor& wih, const Tensor& whh, const Tensor& bih, const Tensor& bhh, int in, int H,
                  const std::vector<double>& x, int T, bool reverse, std::vector<double>& y, int ldy, int off) {
  std::vector<double> h(H, 0.0), c(H, 0.0), z(4 * H);
  for (int s = 0; s < T; ++s) {
    const int t = reverse ? T - 1 - s : s;
    for (int r = 0; r < 4 * H; ++r) {
      double v = bih.data[r] + bhh.data[r];
      for (int i = 0; i < in; ++i) v += wih.data[static_cast<size_t>(r) * in + i] * x[static_cast<size_t>(t) * in + i];
      for (int j = 0; j < H; ++j) v += whh.data[static_cast<size_t>(r) * H + j] * h[j];
      z[r] = v;
    }
    for (int j = 0; j < H; ++j) {
      const double ig = sig(z[j]), fg = sig(z[H + j]), gg = std::tanh(z[2 * H + j]), og = sig(z[3 * H + j]);
      c[j] = fg * c[j] + ig * gg;
      h[j] = og * std::tanh(c[j]);
      y[static_cast<size_t>(t) * ldy + off + j] = h[j];
    }
  }
}

SafeTensors lstm_weights(const std::string& prefix, int in, int H, int layers, bool bi) {
  SafeTensors st;
  for (int n = 0; n < layers; ++n)
    for (int d = 0; d < (bi ? 2 : 1); ++d) {
      const std::string s = "_l" + std::to_string(n) + (d ? "_reverse" : "");
      const int li = n == 0 ? in : (bi ? 2 * H : H);
      st.mutable_tensors()[prefix + ".weight_ih" + s] = rand_tensor({4 * H, li});
      st.mutable_tensors()[prefix + ".weight_hh" + s] = rand_tensor({4 * H, H});
      st.mutable_tensors()[prefix + ".bias_ih" + s] = rand_tensor({4 * H});
      st.mutable_tensors()[prefix + ".bias_hh" + s] = rand_tensor({4 * H});
    }
  return st;
}
}  // namespace

TEST(Layers, LstmTwoLayersMatchesDefinition) {
  const int in = 6, H = 5, T = 40;
  SafeTensors st = lstm_weights("rnn", in, H, 2, false);
  Lstm l = Lstm::load(st, "rnn", in, H, 2, false);
  auto xf = rand_vec(static_cast<size_t>(in) * T);
  std::vector<double> x(xf.begin(), xf.end()), y1(static_cast<size_t>(H) * T), y2(static_cast<size_t>(H) * T);
  const auto& t = st.tensors();
  ref_lstm_dir(t.at("rnn.weight_ih_l0"), t.at("rnn.weight_hh_l0"), t.at("rnn.bias_ih_l0"), t.at("rnn.bias_hh_l0"), in,
               H, x, T, false, y1, H, 0);
  ref_lstm_dir(t.at("rnn.weight_ih_l1"), t.at("rnn.weight_hh_l1"), t.at("rnn.bias_ih_l1"), t.at("rnn.bias_hh_l1"), H,
               H, y1, T, false, y2, H, 0);
  LstmState s;
  s.reserve(l, T);
  std::vector<float> y(static_cast<size_t>(H) * T);
  s.forward(l, xf.data(), T, y.data());
  for (size_t k = 0; k < y.size(); ++k) EXPECT_NEAR(y[k], y2[k], 1e-5);
}

TEST(Layers, BidirectionalLstmMatchesDefinition) {
  const int in = 4, H = 3, T = 25;
  SafeTensors st = lstm_weights("b", in, H, 1, true);
  Lstm l = Lstm::load(st, "b", in, H, 1, true);
  auto xf = rand_vec(static_cast<size_t>(in) * T);
  std::vector<double> x(xf.begin(), xf.end()), ref(static_cast<size_t>(2 * H) * T);
  const auto& t = st.tensors();
  ref_lstm_dir(t.at("b.weight_ih_l0"), t.at("b.weight_hh_l0"), t.at("b.bias_ih_l0"), t.at("b.bias_hh_l0"), in, H, x, T,
               false, ref, 2 * H, 0);
  ref_lstm_dir(t.at("b.weight_ih_l0_reverse"), t.at("b.weight_hh_l0_reverse"), t.at("b.bias_ih_l0_reverse"),
               t.at("b.bias_hh_l0_reverse"), in, H, x, T, true, ref, 2 * H, H);
  LstmState s;
  s.reserve(l, T);
  std::vector<float> y(static_cast<size_t>(2 * H) * T);
  s.forward(l, xf.data(), T, y.data());
  for (size_t k = 0; k < y.size(); ++k) EXPECT_NEAR(y[k], ref[k], 1e-5);
}

TEST(Layers, LstmStreamingEqualsWholeSignal) {
  const int in = 16, H = 32, T = 500;
  SafeTensors st = lstm_weights("rnn", in, H, 2, false);
  Lstm l = Lstm::load(st, "rnn", in, H, 2, false);
  auto x = rand_vec(static_cast<size_t>(in) * T);
  LstmState whole_s, stream_s;
  whole_s.reserve(l, T);
  stream_s.reserve(l, 50);
  std::vector<float> whole(static_cast<size_t>(H) * T), streamed(static_cast<size_t>(H) * T);
  whole_s.forward(l, x.data(), T, whole.data());
  int pos = 0;
  for (int len : chunks(T, 50)) {
    stream_s.forward(l, x.data() + static_cast<size_t>(pos) * in, len, streamed.data() + static_cast<size_t>(pos) * H);
    pos += len;
  }
  EXPECT_LT(max_abs_diff(streamed.data(), whole.data(), whole.size()), 1e-5);
  stream_s.reset();  // reset returns to the initial state
  std::vector<float> again(static_cast<size_t>(H) * 50);
  stream_s.forward(l, x.data(), 50, again.data());
  EXPECT_LT(max_abs_diff(again.data(), whole.data(), again.size()), 1e-6);
}

TEST(Layers, GruMatchesDefinitionAndStreams) {
  const int in = 5, H = 4, T = 120;
  SafeTensors st;
  st.mutable_tensors()["g.weight_ih_l0"] = rand_tensor({3 * H, in});
  st.mutable_tensors()["g.weight_hh_l0"] = rand_tensor({3 * H, H});
  st.mutable_tensors()["g.bias_ih_l0"] = rand_tensor({3 * H});
  st.mutable_tensors()["g.bias_hh_l0"] = rand_tensor({3 * H});
  Gru gru = Gru::load(st, "g", in, H);
  auto x = rand_vec(static_cast<size_t>(in) * T);
  const auto& t = st.tensors();
  const auto &wih = t.at("g.weight_ih_l0").data, &whh = t.at("g.weight_hh_l0").data, &bih = t.at("g.bias_ih_l0").data,
             &bhh = t.at("g.bias_hh_l0").data;
  std::vector<double> h(H, 0.0), ref(static_cast<size_t>(H) * T);
  for (int s = 0; s < T; ++s) {
    std::vector<double> gi(3 * H), gh(3 * H);
    for (int r = 0; r < 3 * H; ++r) {
      gi[r] = bih[r];
      gh[r] = bhh[r];
      for (int i = 0; i < in; ++i) gi[r] += wih[static_cast<size_t>(r) * in + i] * x[static_cast<size_t>(s) * in + i];
      for (int j = 0; j < H; ++j) gh[r] += whh[static_cast<size_t>(r) * H + j] * h[j];
    }
    for (int j = 0; j < H; ++j) {
      const double r = sig(gi[j] + gh[j]), z = sig(gi[H + j] + gh[H + j]);
      const double n = std::tanh(gi[2 * H + j] + r * gh[2 * H + j]);
      h[j] = (1 - z) * n + z * h[j];
      ref[static_cast<size_t>(s) * H + j] = h[j];
    }
  }
  GruState whole_s, stream_s;
  whole_s.reserve(gru, T);
  stream_s.reserve(gru, 9);
  std::vector<float> whole(static_cast<size_t>(H) * T), streamed(whole.size());
  whole_s.forward(gru, x.data(), T, whole.data());
  for (size_t k = 0; k < whole.size(); ++k) EXPECT_NEAR(whole[k], ref[k], 1e-5);
  int pos = 0;
  for (int len : chunks(T, 9)) {
    stream_s.forward(gru, x.data() + static_cast<size_t>(pos) * in, len, streamed.data() + static_cast<size_t>(pos) * H);
    pos += len;
  }
  EXPECT_LT(max_abs_diff(streamed.data(), whole.data(), whole.size()), 1e-5);
}

TEST(Layers, GruReverseDirectionRunsBackwardsIntoAStridedMap) {
  // The backward half of a bidirectional GRU over x equals the forward pass over x reversed in
  // time, read back reversed; with ldy = 2H it lands in the upper half of each output frame.
  const int in = 5, H = 4, T = 37;
  SafeTensors st;
  st.mutable_tensors()["g.weight_ih_l0_reverse"] = rand_tensor({3 * H, in});
  st.mutable_tensors()["g.weight_hh_l0_reverse"] = rand_tensor({3 * H, H});
  st.mutable_tensors()["g.bias_ih_l0_reverse"] = rand_tensor({3 * H});
  st.mutable_tensors()["g.bias_hh_l0_reverse"] = rand_tensor({3 * H});
  Gru gru = Gru::load(st, "g", in, H, true);
  EXPECT_THROW(Gru::load(st, "g", in, H, false), WeightError);
  auto x = rand_vec(static_cast<size_t>(in) * T);
  std::vector<float> xr(x.size());
  for (int t = 0; t < T; ++t)
    std::copy_n(x.data() + static_cast<size_t>(T - 1 - t) * in, in, xr.data() + static_cast<size_t>(t) * in);
  GruState s;
  s.reserve(gru, T);
  std::vector<float> fwd(static_cast<size_t>(H) * T), both(static_cast<size_t>(2 * H) * T, -7.0f);
  s.forward(gru, xr.data(), T, fwd.data());
  s.reset();
  s.forward(gru, x.data(), T, both.data() + H, 2 * H, true);
  for (int t = 0; t < T; ++t) {
    for (int j = 0; j < H; ++j) {
      EXPECT_EQ(both[static_cast<size_t>(t) * 2 * H + H + j], fwd[static_cast<size_t>(T - 1 - t) * H + j]);
      EXPECT_EQ(both[static_cast<size_t>(t) * 2 * H + j], -7.0f) << "lower half untouched";
    }
  }
}

TEST(Layers, AttentionPoolingMatchesSoftmaxAndStreams) {
  const int C = 6, A = 4, T = 200;
  SafeTensors st;
  st.mutable_tensors()["att.proj.weight"] = rand_tensor({A, C}, 2.0f);
  st.mutable_tensors()["att.proj.bias"] = rand_tensor({A});
  st.mutable_tensors()["att.score.weight"] = rand_tensor({1, A}, 4.0f);
  AttentionPooling p = AttentionPooling::load(st, "att", C, A);
  auto x = rand_vec(static_cast<size_t>(C) * T);
  const auto& t = st.tensors();
  std::vector<double> e(T);
  for (int s = 0; s < T; ++s) {
    double v = 0;
    for (int a = 0; a < A; ++a) {
      double u = t.at("att.proj.bias").data[a];
      for (int c = 0; c < C; ++c) u += t.at("att.proj.weight").data[a * C + c] * x[static_cast<size_t>(s) * C + c];
      v += t.at("att.score.weight").data[a] * std::tanh(u);
    }
    e[s] = v;
  }
  const double mx = *std::max_element(e.begin(), e.end());
  double den = 0;
  for (double v : e) den += std::exp(v - mx);
  std::vector<double> ref(C, 0.0);
  for (int s = 0; s < T; ++s)
    for (int c = 0; c < C; ++c) ref[c] += std::exp(e[s] - mx) / den * x[static_cast<size_t>(s) * C + c];
  AttentionPoolingState whole_s, stream_s;
  whole_s.reserve(p, T);
  stream_s.reserve(p, 13);
  whole_s.accumulate(p, x.data(), T);
  int pos = 0;
  for (int len : chunks(T, 13)) {
    stream_s.accumulate(p, x.data() + static_cast<size_t>(pos) * C, len);
    pos += len;
  }
  std::vector<float> zw(C), zs(C);
  whole_s.result(zw);
  stream_s.result(zs);
  for (int c = 0; c < C; ++c) {
    EXPECT_NEAR(zw[c], ref[c], 1e-5);
    EXPECT_NEAR(zs[c], zw[c], 1e-5);
  }
}

TEST(Layers, LoadChecksShapesAndNamesTheTensor) {
  SafeTensors st;
  st.mutable_tensors()["c.weight"] = rand_tensor({4, 2, 8});
  st.mutable_tensors()["c.bias"] = rand_tensor({4});
  EXPECT_NO_THROW(Conv1d::load(st, "c", 2, 4, 8, 4));
  try {
    Conv1d::load(st, "c", 3, 4, 8, 4);
    FAIL();
  } catch (const WeightError& e) {
    EXPECT_NE(std::string(e.what()).find("tensor 'c.weight' has shape (4, 2, 8), expected (4, 3, 8)"), std::string::npos);
  }
  try {
    Lstm::load(st, "lstm", 2, 2, 1, false);
    FAIL();
  } catch (const WeightError& e) {
    EXPECT_NE(std::string(e.what()).find("tensor 'lstm.weight_ih_l0' is missing"), std::string::npos);
  }
}

// A prepacked weight matrix gives the very bits of the unpacked product, for every width (one
// frame at a time as a streaming model runs, and wider), shapes that need several cache blocks
// included; a product with other weights, or wider than prepacked, still runs unpacked.
TEST(Layers, PrepackedProductIsBitIdentical) {
  for (auto [m, k] : {std::pair{768, 257}, std::pair{5, 3}, std::pair{1200, 900}}) {
    const auto a = rand_vec(static_cast<size_t>(m) * k);
    const auto other = rand_vec(static_cast<size_t>(m) * k);
    const int max_n = 20;
    const auto b = rand_vec(static_cast<size_t>(k) * max_n);
    Gemm plain, packed;
    plain.reserve(m, max_n, k);
    packed.reserve(m, max_n, k);
    packed.prepack(a.data(), m, k, m, 4);
    for (int n : {1, 2, 3, 4, 7, 20}) {
      std::vector<float> c1(static_cast<size_t>(m) * n, 0.5f), c2 = c1, c3 = c1, c4 = c1;
      plain.run(m, n, k, a.data(), m, b.data(), k, c1.data(), m);
      packed.run(m, n, k, a.data(), m, b.data(), k, c2.data(), m);
      EXPECT_EQ(c1, c2) << m << "x" << k << ", n = " << n;
      if (n <= 4) {
        EXPECT_TRUE(packed.uses_prepacked(a.data(), m, n, k, m)) << m << "x" << k << ", n = " << n;
      }
      EXPECT_FALSE(packed.uses_prepacked(other.data(), m, n, k, m));
      plain.run(m, n, k, other.data(), m, b.data(), k, c3.data(), m);
      packed.run(m, n, k, other.data(), m, b.data(), k, c4.data(), m);
      EXPECT_EQ(c3, c4) << "other weights, " << m << "x" << k << ", n = " << n;
    }
  }
}
