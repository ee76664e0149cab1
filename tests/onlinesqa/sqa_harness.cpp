#include "sqa_harness.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "masa/nn/safetensors.hpp"
#include "onlinesqa/quality_estimator.hpp"

namespace masa::test {
namespace {

class WindowStats : public agents::sqa::QualityEstimator {
 public:
  WindowStats(double gain, int delay_ms, bool nan) : gain_(gain), delay_ms_(delay_ms), nan_(nan) {}
  void prepare(int) override {}
  agents::sqa::WindowQuality estimate(std::span<const float> w) override {
    if (delay_ms_ > 0) std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms_));
    if (nan_) return {std::nan(""), 0.0};
    const auto e = window_stats(w, gain_);
    return {e.stoi, e.si_sdr_db};
  }
  std::string describe() const override { return "window statistics (test)"; }

 private:
  double gain_;
  int delay_ms_;
  bool nan_;
};

MASA_REGISTER_QUALITY_ESTIMATOR(kTestArch, [](const nn::SafeTensors& st) -> std::unique_ptr<agents::sqa::QualityEstimator> {
  const auto& gain = st.get("gain", {1});
  const auto& meta = st.metadata();
  const int delay = meta.count("delay_ms") ? std::stoi(meta.at("delay_ms")) : 0;
  const bool nan = meta.count("mode") && meta.at("mode") == "nan";
  return std::make_unique<WindowStats>(gain.data[0], delay, nan);
})

}  // namespace

ExpectedQuality window_stats(std::span<const float> w, double gain) {
  double pos = 0, sq = 0;
  for (float v : w) {
    pos += v > 0 ? 1 : 0;
    sq += static_cast<double>(v) * v;
  }
  const double n = static_cast<double>(w.size());
  return {gain * pos / n, 10.0 * std::log10(sq / n)};
}

std::filesystem::path sqa_scratch_dir() {
  auto d = std::filesystem::temp_directory_path() / ("masa_onlinesqa_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

std::filesystem::path write_test_model(const std::string& name, std::map<std::string, std::string> meta,
                                       std::string architecture) {
  meta["architecture"] = std::move(architecture);
  const auto p = sqa_scratch_dir() / name;
  nn::write_safetensors(p, {{"gain", nn::Tensor{{1}, {0.9f}}}}, meta);
  return p;
}

SqaHarness::SqaHarness(size_t capacity) {
  got.resize(capacity);
  agent = rt::AgentRegistry::instance().create("onlinesqa");
  if (!agent) throw std::runtime_error("onlinesqa is not registered");
  agent->declare(decl);
  int i = 0;
  for (auto& p : decl.publishers()) p->bind(this, i++, p->topic());
  agent->attach_clock(this);
}

void SqaHarness::set(const std::string& name, const std::string& value) {
  auto* p = decl.find_param(name);
  if (p == nullptr) throw std::runtime_error("no parameter " + name);
  if (auto err = p->set_from_text(value)) throw std::runtime_error(*err);
}

void SqaHarness::configure(bool realtime) {
  rt::ConfigureContext ctx;
  ctx.instance_name = "onlinesqa";
  ctx.data_dir = sqa_scratch_dir();
  // Live: the live executor's worker thread; offline: the default (synchronous at its due time).
  if (realtime) ctx.deferred_work = rt::make_threaded_work;
  agent->configure(ctx);
  agent->activate();
}

void SqaHarness::step(std::span<const float> x) {
  clock_ = block * rt::kBlockFrames;
  block_end_ = clock_ + rt::kBlockFrames;
  const auto first = static_cast<size_t>(clock_ / 3), last = static_cast<size_t>(block_end_ / 3);
  if (first < x.size()) {
    const size_t end = std::min(last, x.size());
    message_.data.assign(x.subspan(first, end - first));
    message_.size = static_cast<uint16_t>(end - first);
    message_.header.stamp = msg::sample_clock_to_time(static_cast<int64_t>(first) * 3);
    decl.subscriptions().at(0)->deliver(&message_, rt::MessageInfo{});
  }
  agent->process(rt::Block{rt::TimePoint{clock_}, rt::kBlockFrames});
  ++block;
}

void SqaHarness::run(std::span<const float> x) {
  while (static_cast<size_t>(block * rt::kBlockFrames / 3) < x.size() + 4 * 342) step(x);
}

void SqaHarness::publish(int topic_index, const void* m) {
  if (count < got.size()) {
    Publication& p = got[count];
    p.topic = topic_index;
    p.block_end = block_end_;
    if (topic_index == 2) {
      p.quality = *static_cast<const msg::Quality*>(m);
    } else {
      p.value = static_cast<const msg::Float32*>(m)->data;
    }
  }
  ++count;
}

uint64_t SqaHarness::counter(const std::string& name) const {
  for (const auto& c : decl.counters())
    if (c.name() == name) return c.value();
  throw std::runtime_error("no counter " + name);
}

std::vector<Publication> SqaHarness::of_topic(int topic) const {
  std::vector<Publication> v;
  for (size_t i = 0; i < std::min(count, got.size()); ++i)
    if (got[i].topic == topic) v.push_back(got[i]);
  return v;
}

}  // namespace masa::test
