// onlinesqa: sample-accurate windows and hops, VAD gating, exponential smoothing as the paper
// writes it, every bad input counted and not published, deterministic offline publication
// whatever the worker's speed, a live path that never waits, and clear configure errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>
#include <limits>
#include <random>
#include <algorithm>

#include "masa/nn/safetensors.hpp"
#include "masa/quality_estimation/qe_small.hpp"
#include "masa/speech_corpus/speech_corpus.hpp"
#include "sqa_harness.hpp"

using namespace masa;
using masa::test::SqaHarness;
using ::testing::HasSubstr;

namespace {

// Continuous speech (short pauses): every 3 s window is well over 75 % VAD speech.
const std::vector<float>& speech_signal() {
  static const std::vector<float> s = [] {
    speech::CorpusOptions o;
    o.cache_dir = MASA_TEST_CACHE_DIR;
    speech::SpeechCorpus c(o);
    return c.speech_stream("en", 12.0, 16000, 5, 0.05, 0.1);
  }();
  return s;
}

std::string config_error(SqaHarness& h, bool realtime = false) {
  try {
    h.configure(realtime);
  } catch (const rt::ConfigError& e) {
    return e.what();
  }
  return "(configured)";
}

SqaHarness configured(std::map<std::string, std::string> meta = {}, bool realtime = false,
                      std::map<std::string, std::string> params = {}) {
  SqaHarness h;
  h.set("model", test::write_test_model("m.safetensors", std::move(meta)).string());
  for (const auto& [k, v] : params) h.set(k, v);
  h.configure(realtime);
  return h;
}

}  // namespace

TEST(OnlineSqa, SpeechWindowsArePublishedSmoothedAsThePaperWritesIt) {
  const auto& x = speech_signal();
  ASSERT_EQ(x.size(), 12u * 16000u);
  auto h = configured();
  h.run(x);
  const auto q = h.of_topic(2), stoi = h.of_topic(0), sdr = h.of_topic(1);
  // Windows end at 3.0, 4.5, … 12.0 s: 7 of them.
  ASSERT_EQ(q.size(), 7u);
  ASSERT_EQ(stoi.size(), 7u);
  ASSERT_EQ(sdr.size(), 7u);
  EXPECT_EQ(h.counter("windows_assessed"), 7u);
  EXPECT_EQ(h.counter("estimates_published"), 7u);
  double s_q = 0, d_q = 0;
  for (size_t k = 0; k < q.size(); ++k) {
    const size_t end = 48000 + k * 24000;
    const auto e = test::window_stats({x.data() + end - 48000, 48000}, 0.9);
    if (k == 0) {
      s_q = e.stoi;
      d_q = e.si_sdr_db;
    } else {
      s_q = 0.1 * e.stoi + 0.9 * s_q;  // one reading for both metrics: the reference code's
      d_q = 0.1 * e.si_sdr_db + 0.9 * d_q;
    }
    EXPECT_NEAR(q[k].quality.stoi, e.stoi, 1e-5) << k;
    EXPECT_NEAR(q[k].quality.si_sdr, e.si_sdr_db, 1e-4) << k;
    EXPECT_NEAR(q[k].quality.stoi_smoothed, s_q, 1e-5) << k;
    EXPECT_NEAR(q[k].quality.si_sdr_smoothed, d_q, 1e-4) << k;
    EXPECT_EQ(stoi[k].value, q[k].quality.stoi_smoothed);
    EXPECT_EQ(sdr[k].value, q[k].quality.si_sdr_smoothed);
    EXPECT_GE(q[k].quality.speech_share, 0.75f);
    EXPECT_FLOAT_EQ(q[k].quality.window_seconds, 3.0f);
    // Stamp: the sample clock just after the window's last sample.
    EXPECT_EQ(msg::time_to_sample_clock(q[k].quality.header.stamp), static_cast<int64_t>(end) * 3);
    // Published at the end of the block in which the window completed (deadline 15 ms < one block).
    const int64_t completing_block = (static_cast<int64_t>(end) * 3 - 1) / 1024;  // block whose message held sample end-1
    EXPECT_EQ(q[k].block_end, (completing_block + 1) * 1024) << k;
    EXPECT_FLOAT_EQ(q[k].quality.response_time, 1024.0f / 48000.0f);
  }
  EXPECT_EQ(h.counter("estimates_late"), 0u);
  EXPECT_GT(h.counter("vad_speech_frames"), h.counter("vad_frames") * 8 / 10);
}

TEST(OnlineSqa, WindowAndHopAreSampleAccurate) {
  const auto& x = speech_signal();
  auto h = configured({}, false, {{"window", "2.34567"}, {"hop", "0.70001"}, {"min_speech_share", "0"}});
  h.run(x);
  const auto q = h.of_topic(2);
  const int64_t w = 37531, hop = 11200;  // round(2.34567·16000), round(0.70001·16000)
  const size_t expected = static_cast<size_t>((static_cast<int64_t>(x.size()) - w) / hop + 1);
  ASSERT_EQ(q.size(), expected);
  for (size_t k = 0; k < q.size(); ++k) {
    const int64_t end = w + static_cast<int64_t>(k) * hop;
    EXPECT_EQ(msg::time_to_sample_clock(q[k].quality.header.stamp), end * 3);
    const auto e = test::window_stats({x.data() + end - w, static_cast<size_t>(w)}, 0.9);
    EXPECT_NEAR(q[k].quality.stoi, e.stoi, 1e-5);
  }
}

TEST(OnlineSqa, SilenceIsNotAssessedAndCounted) {
  auto h = configured();
  const std::vector<float> zeros(10 * 16000, 0.0f);
  h.run(zeros);
  EXPECT_EQ(h.count, 0u);
  EXPECT_EQ(h.counter("windows_silent"), 5u);  // 3, 4.5, 6, 7.5, 9 s
  EXPECT_EQ(h.counter("windows_assessed"), 0u);
  EXPECT_EQ(h.counter("vad_speech_frames"), 0u);
}

TEST(OnlineSqa, NonFiniteSamplesSpoilOnlyTheWindowsHoldingThem) {
  auto x = speech_signal();
  x[16000 * 5] = std::nanf("");  // inside the windows ending at 6.0 and 7.5 s
  x[16000 * 10] = std::numeric_limits<float>::infinity();  // inside 10.5 and 12.0
  auto h = configured();
  h.run(x);
  EXPECT_EQ(h.counter("windows_non_finite"), 4u);
  EXPECT_EQ(h.of_topic(2).size(), 3u);
  for (const auto& p : h.of_topic(2)) EXPECT_TRUE(std::isfinite(p.quality.stoi_smoothed));
}

TEST(OnlineSqa, ClippedAudioIsNotAssessed) {
  auto x = speech_signal();
  for (auto& v : x) v = std::clamp(v * 40.0f, -1.0f, 1.0f);
  auto h = configured();
  h.run(x);
  EXPECT_EQ(h.count, 0u);
  EXPECT_EQ(h.counter("windows_clipped"), 7u);
}

TEST(OnlineSqa, WindowsWithTooLittleSpeechAreNotAssessed) {
  // 0.8 s of speech in every 3 s, the rest faint noise (≈ −80 dBFS): loud enough a window is not
  // silence, far too little speech.
  std::vector<float> x(10 * 16000);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (size_t i = 0; i < x.size(); ++i) x[i] = (i % 48000) < 12800 ? speech_signal()[i] : 0.0002f * u(rng);
  auto h = configured();
  h.run(x);
  EXPECT_EQ(h.count, 0u);
  EXPECT_EQ(h.counter("windows_low_speech"), 5u);
  EXPECT_EQ(h.counter("windows_silent"), 0u);
  // With no speech requirement the same windows are assessed.
  auto any = configured({}, false, {{"min_speech_share", "0"}});
  any.run(x);
  EXPECT_EQ(any.of_topic(2).size(), 5u);
  EXPECT_LT(any.of_topic(2)[0].quality.speech_share, 0.75f);
}

TEST(OnlineSqa, OfflinePublicationDoesNotDependOnTheWorkersSpeed) {
  const auto& x = speech_signal();
  auto fast = configured();
  fast.run(x);
  // 40 ms per window: slower than one block; offline the agent waits for it at the deadline.
  auto slow = configured({{"delay_ms", "40"}});
  slow.run(x);
  ASSERT_EQ(fast.count, slow.count);
  ASSERT_EQ(fast.count, 21u);
  for (size_t i = 0; i < fast.count; ++i) {
    EXPECT_EQ(fast.got[i].topic, slow.got[i].topic);
    EXPECT_EQ(fast.got[i].block_end, slow.got[i].block_end);
    EXPECT_EQ(fast.got[i].value, slow.got[i].value);
    EXPECT_EQ(fast.got[i].quality, slow.got[i].quality);
  }
  EXPECT_EQ(slow.counter("estimates_late"), 0u);
}

TEST(OnlineSqa, LongerDeadlinePublishesAtTheBlockItFallsIn) {
  const auto& x = speech_signal();
  auto h = configured({}, false, {{"deadline", "0.1"}});  // 4800 samples: the 5th block after completion
  h.run(x);
  const auto q = h.of_topic(2);
  ASSERT_EQ(q.size(), 7u);
  for (const auto& p : q) EXPECT_FLOAT_EQ(p.quality.response_time, 5.0f * 1024.0f / 48000.0f);
}

TEST(OnlineSqa, LiveNeverWaitsAndCountsLateEstimates) {
  const auto& x = speech_signal();
  auto h = configured({{"delay_ms", "300"}}, true);
  // Up to the block that completes the first window (3.0 s = clock 144000 → block 140).
  while (h.block <= 140) h.step(x);
  EXPECT_EQ(h.counter("windows_assessed"), 1u);
  EXPECT_EQ(h.count, 0u);  // the worker is still sleeping: process() returned without it
  h.step(x);               // the deadline has passed: counted late, still not waited for
  EXPECT_EQ(h.counter("estimates_late"), 1u);
  EXPECT_EQ(h.count, 0u);
  const auto t0 = std::chrono::steady_clock::now();
  while (h.count == 0 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    h.agent->process(rt::Block{rt::TimePoint{h.block * 1024}, 1024});
  }
  ASSERT_EQ(h.of_topic(2).size(), 1u);
  const auto e = test::window_stats({x.data(), 48000}, 0.9);
  EXPECT_NEAR(h.of_topic(2)[0].quality.stoi, e.stoi, 1e-5);
  EXPECT_EQ(h.counter("estimates_late"), 1u);
}

TEST(OnlineSqa, LiveCountsWindowsDroppedWhileEverySlotIsBusy) {
  const auto& x = speech_signal();
  auto h = configured({{"delay_ms", "400"}}, true, {{"hop", "0.1"}, {"min_speech_share", "0"}});
  while (h.block < 250) h.step(x);  // 30 windows ending in ~2.3 s of input, ~0.5 s wall time
  EXPECT_GT(h.counter("windows_busy"), 0u);
  EXPECT_LE(h.counter("windows_assessed"), h.counter("windows_busy") + 4u + 30u);
}

TEST(OnlineSqa, ModelFailuresAreCountedAndNothingIsPublished) {
  const auto& x = speech_signal();
  auto h = configured({{"mode", "nan"}});
  h.run(x);
  EXPECT_EQ(h.count, 0u);
  EXPECT_EQ(h.counter("estimates_failed"), 7u);
}

TEST(OnlineSqa, MissingModelIsAClearConfigureError) {
  SqaHarness h;
  h.set("model", "models/none-here.safetensors");
  const auto m = config_error(h);
  EXPECT_THAT(m, HasSubstr("parameter model: quality model "));
  EXPECT_THAT(m, HasSubstr((test::sqa_scratch_dir() / "models/none-here.safetensors").string()));
  EXPECT_THAT(m, HasSubstr("does not exist"));
  EXPECT_THAT(m, HasSubstr("'test-window-stats'"));
  SqaHarness def;  // the default file is not shipped until a model is trained
  EXPECT_THAT(config_error(def), HasSubstr("models/qe-small.safetensors"));
}

TEST(OnlineSqa, MismatchedModelIsAClearConfigureError) {
  SqaHarness other;
  other.set("model", test::write_test_model("demucs.safetensors", {}, "demucs").string());
  EXPECT_THAT(config_error(other), HasSubstr("architecture 'demucs' is not a quality estimator; expected "));
  const auto cut = test::write_test_model("cut.safetensors");
  std::filesystem::resize_file(cut, std::filesystem::file_size(cut) - 2);
  SqaHarness broken;
  broken.set("model", cut.string());
  EXPECT_THAT(config_error(broken), HasSubstr("parameter model: "));
  EXPECT_THAT(config_error(broken), HasSubstr("cut.safetensors"));
  // Tensors that do not fit the architecture: the loader's message, with the file.
  const auto p = test::sqa_scratch_dir() / "noshape.safetensors";
  nn::write_safetensors(p, {{"gain", nn::Tensor{{2}, {1.0f, 2.0f}}}}, {{"architecture", test::kTestArch}});
  SqaHarness shape;
  shape.set("model", p.string());
  const auto m = config_error(shape);
  EXPECT_THAT(m, HasSubstr("noshape.safetensors (architecture 'test-window-stats'): "));
  EXPECT_THAT(m, HasSubstr("gain"));
  const auto nometa = test::sqa_scratch_dir() / "nometa.safetensors";
  nn::write_safetensors(nometa, {{"gain", nn::Tensor{{1}, {1.0f}}}}, {});
  SqaHarness none;
  none.set("model", nometa.string());
  EXPECT_THAT(config_error(none), HasSubstr("no 'architecture' in its metadata"));
}

TEST(OnlineSqa, ParametersAreValidated) {
  SqaHarness h;
  EXPECT_THROW(h.set("window", "0.1"), std::runtime_error);
  EXPECT_THROW(h.set("hop", "20"), std::runtime_error);
  EXPECT_THROW(h.set("stoi_alpha", "1.5"), std::runtime_error);
  EXPECT_THROW(h.set("vad_likelihood", "sometimes"), std::runtime_error);
  EXPECT_NO_THROW(h.set("vad_likelihood", "high"));
  EXPECT_NO_THROW(h.set("deadline", "0"));
}

namespace {
std::filesystem::path write_qe_small(const std::string& name) {
  const auto p = test::sqa_scratch_dir() / name;
  nn::write_safetensors(p, quality::qe_small_random_state(17), quality::qe_small_metadata());
  return p;
}
}  // namespace

TEST(OnlineSqa, RunsQeSmallFromItsModelFile) {
  const auto& x = speech_signal();
  SqaHarness h;
  h.set("model", write_qe_small("qe.safetensors").string());
  h.configure(false);
  h.run(x);
  const auto q = h.of_topic(2);
  ASSERT_EQ(q.size(), 7u);
  // The agent publishes what QE-S says about each window (random weights: values, not quality).
  quality::QeSmallWeights w = quality::QeSmallWeights::load(test::sqa_scratch_dir() / "qe.safetensors");
  quality::QeSmall model;
  model.configure(w, 48000);
  for (size_t k = 0; k < q.size(); ++k) {
    const auto e = model.process({x.data() + k * 24000, 48000});
    EXPECT_FLOAT_EQ(q[k].quality.stoi, static_cast<float>(e.stoi)) << k;
    EXPECT_FLOAT_EQ(q[k].quality.si_sdr, static_cast<float>(e.si_sdr_db)) << k;
    EXPECT_GT(q[k].quality.stoi, 0.0f);
    EXPECT_LT(q[k].quality.stoi, 1.0f);
  }
}

TEST(OnlineSqa, QeSmallFileWithWrongTensorsIsAClearConfigureError) {
  auto state = quality::qe_small_random_state(3);
  state.erase(state.begin());
  const auto missing_name = quality::qe_small_random_state(3).begin()->first;
  const auto p = test::sqa_scratch_dir() / "qe_missing.safetensors";
  nn::write_safetensors(p, state, quality::qe_small_metadata());
  SqaHarness h;
  h.set("model", p.string());
  const auto m = config_error(h);
  EXPECT_THAT(m, HasSubstr("parameter model: quality model "));
  EXPECT_THAT(m, HasSubstr("(architecture 'qe-s')"));
  EXPECT_THAT(m, HasSubstr(missing_name));
}
