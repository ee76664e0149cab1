// Steady-state calls of every layer allocate nothing (operator new and malloc both counted).
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>
#include <vector>

#include "allocation_counter.hpp"
#include "masa/nn/layers.hpp"

using namespace masa::nn;

namespace {
Tensor rnd(std::vector<int64_t> shape) {
  static std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-0.3f, 0.3f);
  Tensor t;
  t.shape = std::move(shape);
  t.data.resize(static_cast<size_t>(t.numel()));
  for (auto& v : t.data) v = u(rng);
  return t;
}
}  // namespace

TEST(NnAllocation, CounterSeesMallocAndNew) {
  masa::test::start_counting_allocations();
  void* volatile p = std::malloc(100);  // volatile: the compiler may not elide the pairs
  int* volatile q = new int(3);
  const long n = masa::test::stop_counting_allocations();
  std::free(p);
  delete q;
  EXPECT_EQ(n, 2);
}

TEST(NnAllocation, LayersAllocateNothingAfterReserve) {
  // Big enough that Eigen's GEMM would take its packing buffers from the heap.
  const int C = 256, T = 512, H = 256;
  Conv1d conv = Conv1d::from_torch(rnd({2 * C, C, 8}), rnd({2 * C}), 4);
  ConvTranspose1d convt = ConvTranspose1d::from_torch(rnd({C, C, 8}), rnd({C}), 4);
  SafeTensors st;
  for (const char* p : {"l"}) {
    st.mutable_tensors()[std::string(p) + ".weight_ih_l0"] = rnd({4 * H, C});
    st.mutable_tensors()[std::string(p) + ".weight_hh_l0"] = rnd({4 * H, H});
    st.mutable_tensors()[std::string(p) + ".bias_ih_l0"] = rnd({4 * H});
    st.mutable_tensors()[std::string(p) + ".bias_hh_l0"] = rnd({4 * H});
  }
  st.mutable_tensors()["g.weight_ih_l0"] = rnd({3 * H, C});
  st.mutable_tensors()["g.weight_hh_l0"] = rnd({3 * H, H});
  st.mutable_tensors()["g.bias_ih_l0"] = rnd({3 * H});
  st.mutable_tensors()["g.bias_hh_l0"] = rnd({3 * H});
  st.mutable_tensors()["a.proj.weight"] = rnd({64, C});
  st.mutable_tensors()["a.proj.bias"] = rnd({64});
  st.mutable_tensors()["a.score.weight"] = rnd({1, 64});
  Lstm lstm = Lstm::load(st, "l", C, H, 1, false);
  Gru gru = Gru::load(st, "g", C, H);
  AttentionPooling att = AttentionPooling::load(st, "a", C, 64);
  Linear lin = Linear::from_torch(rnd({C, C}), rnd({C}));

  Gemm g;
  conv.reserve(g, T);
  convt.reserve(g, T);
  lin.reserve(g, T);
  Conv1dStream cs;
  cs.reserve(conv, T);
  ConvTranspose1dStream ts;
  ts.reserve(convt, T);
  LstmState ls;
  ls.reserve(lstm, T);
  GruState gs;
  gs.reserve(gru, T);
  AttentionPoolingState as;
  as.reserve(att, T);
  std::vector<float> x(static_cast<size_t>(C) * T * 4, 0.1f), y(static_cast<size_t>(2 * C) * T * 4 + 4096);
  std::vector<float> z(C);
  auto step = [&](int n) {
    conv.forward(x.data(), n, y.data(), g);
    convt.forward(x.data(), n, y.data(), g);
    lin.forward(x.data(), n, y.data(), g);
    cs.process(conv, x.data(), n, y.data());
    ts.process(convt, x.data(), n, y.data());
    ls.forward(lstm, x.data(), n, y.data());
    gs.forward(gru, x.data(), n, y.data());
    as.accumulate(att, x.data(), n);
    as.result(z);
    glu(x.data(), C / 2, n, y.data());
  };
  step(T);  // warm-up (first-call statics such as Eigen's cache-size query)
  masa::test::start_counting_allocations();
  for (int n : {T, 1, 7, 100, 333, T}) step(n);
  EXPECT_EQ(masa::test::stop_counting_allocations(), 0);
}

// One frame at a time through prepacked weights (a streaming model's path) allocates nothing.
TEST(NnAllocation, PrepackedProductsAllocateNothing) {
  const int C = 257, H = 192;
  Linear lin = Linear::from_torch(rnd({H, C}), rnd({H}));
  Gemm g;
  lin.reserve(g, 1);
  std::vector<float> x(C, 0.1f), y(H);
  lin.forward(x.data(), 1, y.data(), g);
  masa::test::start_counting_allocations();
  for (int i = 0; i < 10; ++i) lin.forward(x.data(), 1, y.data(), g);
  EXPECT_EQ(masa::test::stop_counting_allocations(), 0);
}
