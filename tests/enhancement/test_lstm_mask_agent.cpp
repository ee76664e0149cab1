// The lstmmask agents: published audio is the engine's stream with its latency removed, each
// message stamped with the input sample clock of its first sample; refusals name the file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "agent_harness.hpp"
#include "masa/enhancement/lstm_mask.hpp"

using namespace masa;
using ::testing::HasSubstr;

namespace {

std::filesystem::path write_mask_model(int inputs, const std::string& name) {
  enhancement::LstmMaskConfig c;
  c.n_fft = 256;
  c.hidden = 16;
  c.inputs = inputs;
  c.max_gain = 1.0;
  c.initial_gain = 0.5;
  const auto p = test::scratch_dir() / name;
  nn::write_safetensors(p, enhancement::lstm_mask_random_state(c, 3), c.to_metadata());
  return p;
}

msg::JackAudio message(const float* x, size_t n, int64_t clock) { return test::audio_message(x, n, clock); }

}  // namespace

TEST(LstmMaskAgent, PublishesTheStreamAlignedWithItsInputStamps) {
  const auto path = write_mask_model(1, "mask.safetensors");
  test::Harness h("lstmmask", 64);
  h.set("model", path.string());
  h.set("message_frames", "1000");
  h.set("dry", "0");  // the engine's output as it is (the default mixes 0.2 of the input back in)
  h.configure();
  EXPECT_EQ(h.agent->latency_samples(), 255 * 3);
  const int n_msgs = 12;
  const size_t len = 700;  // message sizes that do not divide the output's
  const auto x = test::test_signal(len * n_msgs, 2);
  const int64_t base = 96000;
  for (int k = 0; k < n_msgs; ++k) h.deliver(message(x.data() + len * k, len, base + 3 * static_cast<int64_t>(len) * k));
  // 8400 samples in, 255 of them still inside the model: 8 whole messages out.
  ASSERT_EQ(h.sink.count, 8u);
  enhancement::LstmMaskWeights w = enhancement::LstmMaskWeights::load(nn::SafeTensors::load(path));
  enhancement::LstmMask ref;
  ref.configure(w, static_cast<int>(x.size()));
  std::vector<float> y(x.size());
  ref.process(x, {}, y);
  for (size_t j = 0; j < h.sink.count; ++j) {
    const auto& m = h.sink.got[j];
    ASSERT_EQ(m.data.size(), 1000u);
    EXPECT_EQ(msg::time_to_sample_clock(m.header.stamp), base + 3 * 1000 * static_cast<int64_t>(j)) << j;
    for (size_t i = 0; i < 1000; ++i) ASSERT_FLOAT_EQ(m.data[i], y[j * 1000 + i + 255]) << j << " " << i;
  }
}

TEST(LstmMaskAgent, DryOnePublishesTheInputUnchanged) {
  const auto path = write_mask_model(2, "maskmix.safetensors");
  test::Harness h("lstmmaskmix", 64);
  h.set("model", path.string());
  h.set("dry", "1");
  h.configure();
  const auto t = test::test_signal(4096, 3), q = test::test_signal(4096, 4);
  std::vector<float> stereo(2 * 1024);
  for (int k = 0; k < 4; ++k) {
    for (size_t i = 0; i < 1024; ++i) {
      stereo[2 * i] = t[1024 * k + i];
      stereo[2 * i + 1] = q[1024 * k + i];
    }
    h.deliver(message(stereo.data(), stereo.size(), 3 * 1024 * k));
  }
  ASSERT_EQ(h.sink.count, 3u);
  for (size_t j = 0; j < 3; ++j)
    for (size_t i = 0; i < 1024; ++i) ASSERT_NEAR(h.sink.got[j].data[i], t[1024 * j + i], 1e-5) << j << " " << i;
}

TEST(LstmMaskAgent, RefusesAMissingFileOrAnotherArchitecture) {
  test::Harness h("lstmmask", 4);
  h.set("model", "/nonexistent/m.safetensors");
  try {
    h.configure();
    ADD_FAILURE() << "configured without a model";
  } catch (const rt::ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/m.safetensors (parameter model) does not exist"));
    EXPECT_THAT(e.what(), HasSubstr("masa-train lstmmask"));
  }
  test::Harness h2("lstmmask", 4);
  h2.set("model", write_mask_model(2, "other.safetensors").string());
  try {
    h2.configure();
    ADD_FAILURE() << "configured with a lstmmaskmix model";
  } catch (const rt::ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("architecture 'lstmmaskmix', this agent needs 'lstmmask'"));
  }
}
