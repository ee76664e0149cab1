#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "agent_harness.hpp"
#include "masa/enhancement/demucs_stream.hpp"

using namespace masa;
using ::testing::AllOf;
using ::testing::HasSubstr;

namespace {
std::string config_error(test::Harness& h) {
  try {
    h.configure();
  } catch (const rt::ConfigError& e) {
    return e.what();
  }
  return "";
}

msg::JackAudio message(const float* x, size_t n, int64_t clock) { return test::audio_message(x, n, clock); }

// n_msgs /jackaudiostereo messages of 1024 [target, interference] frames.
void deliver_stereo(test::Harness& h, const std::vector<float>& t, const std::vector<float>& q, int n_msgs) {
  std::vector<float> inter(2048);
  for (int k = 0; k < n_msgs; ++k) {
    for (int i = 0; i < 1024; ++i) {
      inter[2 * i] = t[1024 * k + i];
      inter[2 * i + 1] = q[1024 * k + i];
    }
    h.deliver(message(inter.data(), 2048, 3 * 1024 * k));
  }
}

// What the agent must produce: per block the running-power normalisation, one offline pass, and
// the scale restored.
std::vector<float> expected_output(const enhancement::DemucsWeights* w, const enhancement::DemucsMixWeights* mw,
                                   const std::vector<float>& target, const std::vector<float>& interf, int block) {
  enhancement::Demucs d;
  enhancement::DemucsMix dm;
  if (w) d.configure(*w, block);
  if (mw) dm.configure(*mw, block);
  std::vector<float> out;
  double var = 0;
  for (size_t b = 0; (b + 1) * block <= target.size(); ++b) {
    std::vector<float> x(target.begin() + b * block, target.begin() + (b + 1) * block), y(block);
    double v = 0;
    for (float s : x) v += static_cast<double>(s) * s;
    v /= block;
    const double n = static_cast<double>(b + 1);
    var = v / n + (1 - 1 / n) * var;
    const float scale = static_cast<float>(1e-3 + std::sqrt(var));
    for (auto& s : x) s /= scale;
    if (w) {
      d.process(x, y);
    } else {
      std::vector<float> q(interf.begin() + b * block, interf.begin() + (b + 1) * block);
      dm.process(x, q, y, {});
    }
    for (float s : y) out.push_back(s * scale);
  }
  return out;
}
}  // namespace

TEST(DemucsAgent, RefusesToStartWithoutWeightFileAndSaysWhichItNeeds) {
  test::Harness h("demucs", 4);
  h.set("model", "models/none-here.safetensors");
  const auto msg = config_error(h);
  EXPECT_THAT(msg, HasSubstr((test::scratch_dir() / "models/none-here.safetensors").string()));
  EXPECT_THAT(msg, HasSubstr("does not exist"));
  EXPECT_THAT(msg, HasSubstr("architecture 'demucs'"));
  EXPECT_THAT(msg, HasSubstr("masa convert-demucs"));
  test::Harness def("demucsmix", 4);  // the default file is not shipped until trained models exist
  EXPECT_THAT(config_error(def), HasSubstr("models/demucsmix-small.safetensors"));
}

TEST(DemucsAgent, RejectsAModelOfTheOtherArchitectureOrABrokenFile) {
  test::Harness h("demucs", 4);
  h.set("model", test::write_model("demucsmix", "mix_for_demucs.safetensors").string());
  EXPECT_THAT(config_error(h), HasSubstr("architecture 'demucsmix', this agent needs 'demucs'"));
  const auto p = test::write_model("demucs", "cut.safetensors");
  std::filesystem::resize_file(p, std::filesystem::file_size(p) - 100);
  test::Harness cut("demucs", 4);
  cut.set("model", p.string());
  EXPECT_THAT(config_error(cut), HasSubstr("truncated"));
  auto c = test::small_config();
  c.sample_rate = 8000;
  test::Harness rate("demucs", 4);
  rate.set("model", test::write_model("demucs", "rate.safetensors", c).string());
  EXPECT_THAT(config_error(rate), HasSubstr("sample_rate 8000"));
}

TEST(DemucsAgent, InputLengthRangeIsTheSweepOfThePaper) {
  test::Harness h("demucs", 4);
  EXPECT_THROW(h.set("input_length", "0.032"), std::runtime_error);
  EXPECT_THROW(h.set("input_length", "2.0"), std::runtime_error);
  EXPECT_NO_THROW(h.set("input_length", "0.064"));
  EXPECT_NO_THROW(h.set("input_length", "1.024"));
}

TEST(DemucsAgent, EnhancesBlocksDelayedByOneBlockWithInputStamps) {
  const auto path = test::write_model("demucs", "mono.safetensors");
  test::Harness h("demucs", 64);
  h.set("model", path.string());
  h.set("input_length", "0.256");  // 4096 samples
  h.set("streaming", "false");
  h.configure();
  EXPECT_EQ(h.agent->latency_samples(), 4096 * 3);
  const int n_msgs = 20;
  const auto x = test::test_signal(1024 * n_msgs, 1);
  const int64_t base = 480000;  // the input's sample clock at its first sample
  for (int k = 0; k < n_msgs; ++k) h.deliver(message(x.data() + 1024 * k, 1024, base + 3 * 1024 * k));
  // Output message j is due once input message j + 4 has arrived.
  ASSERT_EQ(h.sink.count, static_cast<size_t>(n_msgs - 4));
  const auto st = nn::SafeTensors::load(path);
  const auto w = enhancement::DemucsWeights::load(st);
  const auto ref = expected_output(&w, nullptr, x, {}, 4096);
  for (size_t j = 0; j < h.sink.count; ++j) {
    const auto& m = h.sink.got[j];
    ASSERT_EQ(m.data.size(), 1024u);
    EXPECT_EQ(m.size, 1024);
    EXPECT_EQ(msg::time_to_sample_clock(m.header.stamp), base + 3 * 1024 * static_cast<int64_t>(j));
    for (size_t i = 0; i < 1024; ++i) ASSERT_FLOAT_EQ(m.data[i], ref[j * 1024 + i]) << j << " " << i;
  }
}

TEST(DemucsAgent, OddSizedMessagesStillGiveWholeOutputMessages) {
  test::Harness h("demucs", 64);
  h.set("model", test::write_model("demucs", "mono2.safetensors").string());
  h.set("input_length", "0.128");  // 2048
  h.set("streaming", "false");
  h.configure();
  const auto x = test::test_signal(700 * 30, 2);
  for (int k = 0; k < 30; ++k) h.deliver(message(x.data() + 700 * k, 700, 3 * 700 * k));
  // 21000 samples in: outputs up to 21000 − 2048 are due → 18 whole messages.
  EXPECT_EQ(h.sink.count, static_cast<size_t>((21000 - 2048) / 1024));
  for (size_t j = 0; j < h.sink.count; ++j) EXPECT_EQ(msg::time_to_sample_clock(h.sink.got[j].header.stamp), 3 * 1024 * static_cast<int64_t>(j));
}

TEST(DemucsMixAgent, EnhancesTheTargetWithTheInterference) {
  const auto path = test::write_model("demucsmix", "mix.safetensors");
  test::Harness h("demucsmix", 64);
  h.set("model", path.string());
  h.set("input_length", "0.128");
  h.set("streaming", "false");
  h.configure();
  const int n_msgs = 8;
  const auto t = test::test_signal(1024 * n_msgs, 3), q = test::test_signal(1024 * n_msgs, 4);
  deliver_stereo(h, t, q, n_msgs);
  ASSERT_EQ(h.sink.count, static_cast<size_t>(n_msgs - 2));
  const auto st = nn::SafeTensors::load(path);
  const auto w = enhancement::DemucsMixWeights::load(st);
  const auto ref = expected_output(nullptr, &w, t, q, 2048);
  for (size_t j = 0; j < h.sink.count; ++j)
    for (size_t i = 0; i < 1024; ++i) ASSERT_FLOAT_EQ(h.sink.got[j].data[i], ref[j * 1024 + i]);
  float odd[3] = {0.1f, 0.2f, 0.3f};
  h.deliver(message(odd, 3, 0));
  EXPECT_EQ(h.warning("odd_stereo")->count(), 1u);
}

TEST(DemucsAgent, NonFiniteInputIsZeroedAndWarned) {
  test::Harness h("demucs", 16);
  h.set("model", test::write_model("demucs", "mono3.safetensors").string());
  h.set("input_length", "0.064");
  h.configure();
  auto x = test::test_signal(1024 * 4, 5);
  x[100] = std::nanf("");
  for (int k = 0; k < 4; ++k) h.deliver(message(x.data() + 1024 * k, 1024, 0));
  EXPECT_EQ(h.warning("bad_input")->count(), 1u);
  for (size_t j = 0; j < h.sink.count; ++j)
    for (float v : h.sink.got[j].data) ASSERT_TRUE(std::isfinite(v));
}

// Streaming (the default): the model's state runs on from block to block; the output equals
// DemucsStream over the whole input, its first latency() samples (before the stream) dropped.
TEST(DemucsAgent, StreamsTheModelAcrossBlocksWithInputStamps) {
  const auto path = test::write_model("demucs", "stream.safetensors");
  test::Harness h("demucs", 64);
  h.set("model", path.string());
  h.set("input_length", "0.256");  // 4096 samples
  h.configure();
  const auto st = nn::SafeTensors::load(path);
  const auto w = enhancement::DemucsWeights::load(st);
  enhancement::DemucsStream ref_stream;
  ref_stream.configure(w, 4096);
  const int D = ref_stream.latency();
  EXPECT_EQ(h.agent->latency_samples(), (4096 + D) * 3);
  const int n_msgs = 20;
  const auto x = test::test_signal(1024 * n_msgs, 1);
  const int64_t base = 480000;
  for (int k = 0; k < n_msgs; ++k) h.deliver(message(x.data() + 1024 * k, 1024, base + 3 * 1024 * k));
  ASSERT_EQ(h.sink.count, static_cast<size_t>((1024 * n_msgs - D) / 1024));
  std::vector<float> ref(x.size());
  for (size_t at = 0; at < x.size(); at += 4096)
    ref_stream.process(std::span<const float>(x.data() + at, 4096), std::span<float>(ref.data() + at, 4096));
  for (size_t j = 0; j < h.sink.count; ++j) {
    const auto& m = h.sink.got[j];
    EXPECT_EQ(msg::time_to_sample_clock(m.header.stamp), base + 3 * 1024 * static_cast<int64_t>(j));
    for (size_t i = 0; i < 1024; ++i) ASSERT_FLOAT_EQ(m.data[i], ref[j * 1024 + i + static_cast<size_t>(D)]) << j << " " << i;
  }
}

TEST(DemucsAgent, StreamingOutputDoesNotDependOnInputLength) {
  const auto path = test::write_model("demucs", "stream2.safetensors");
  const auto x = test::test_signal(1024 * 24, 6);
  auto run = [&](const char* input_length) {
    test::Harness h("demucs", 64);
    h.set("model", path.string());
    h.set("input_length", input_length);
    h.configure();
    for (int k = 0; k < 24; ++k) h.deliver(message(x.data() + 1024 * k, 1024, 3 * 1024 * k));
    std::vector<float> y;
    for (size_t j = 0; j < h.sink.count; ++j) y.insert(y.end(), h.sink.got[j].data.begin(), h.sink.got[j].data.end());
    return y;
  };
  const auto a = run("0.064"), b = run("0.512");
  ASSERT_GT(b.size(), 8192u);
  float peak = 0, diff = 0;
  for (size_t i = 0; i < b.size(); ++i) {
    peak = std::max(peak, std::abs(a[i]));
    diff = std::max(diff, std::abs(a[i] - b[i]));
  }
  EXPECT_LT(diff, 1e-5f * peak);
}

TEST(DemucsMixAgent, StreamsTheTargetWithTheInterference) {
  const auto path = test::write_model("demucsmix", "mixstream.safetensors");
  test::Harness h("demucsmix", 64);
  h.set("model", path.string());
  h.set("input_length", "0.128");
  h.set("dry", "0.25");
  h.configure();
  const int n_msgs = 8;
  const auto t = test::test_signal(1024 * n_msgs, 3), q = test::test_signal(1024 * n_msgs, 4);
  deliver_stereo(h, t, q, n_msgs);
  const auto st = nn::SafeTensors::load(path);
  const auto w = enhancement::DemucsMixWeights::load(st);
  enhancement::DemucsMixStream ref_stream;
  ref_stream.configure(w, 2048);
  const auto D = static_cast<size_t>(ref_stream.latency());
  std::vector<float> ref(t.size());
  for (size_t at = 0; at < t.size(); at += 2048)
    ref_stream.process(std::span<const float>(t.data() + at, 2048), std::span<const float>(q.data() + at, 2048),
                       std::span<float>(ref.data() + at, 2048), 0.25f);
  ASSERT_EQ(h.sink.count, (t.size() - D) / 1024);
  for (size_t j = 0; j < h.sink.count; ++j)
    for (size_t i = 0; i < 1024; ++i) ASSERT_FLOAT_EQ(h.sink.got[j].data[i], ref[j * 1024 + i + D]);
}

TEST(DemucsAgent, StreamingRefusesANonCausalModelAndSaysHowToRunIt) {
  auto c = test::small_config();
  c.causal = false;
  const auto path = test::write_model("demucs", "noncausal.safetensors", c);
  test::Harness h("demucs", 64);
  h.set("model", path.string());
  EXPECT_THAT(config_error(h), AllOf(HasSubstr("causal"), HasSubstr("streaming: false")));
  h.set("streaming", "false");
  EXPECT_EQ(config_error(h), "");
}
