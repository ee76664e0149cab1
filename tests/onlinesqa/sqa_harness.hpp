#pragma once
// Drives an onlinesqa agent directly on a simulated clock, as the offline executor does: block k
// delivers the 16 kHz samples [⌊1024k/3⌋, ⌊1024(k+1)/3⌋) in one /jackaudio_filtered message, then
// calls process(). What the agent publishes is kept in preallocated storage (no allocation while
// an allocation test counts).
//
// The estimator behind the agent is "test-window-stats", registered here: stoi = gain × the share
// of positive samples, si_sdr = 20·log10(rms) dB, after sleeping delay_ms (metadata) on the
// worker; mode "nan" returns NaN. Tests compute the same numbers from the window they expect.
#include <filesystem>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "masa/messages/messages.hpp"
#include "masa/runtime/registry.hpp"

namespace masa::test {

inline constexpr const char* kTestArch = "test-window-stats";

struct ExpectedQuality {
  double stoi, si_sdr_db;
};
ExpectedQuality window_stats(std::span<const float> w, double gain = 1.0);

std::filesystem::path sqa_scratch_dir();
// Writes a model file of the test estimator (or of any architecture, for refusal tests).
std::filesystem::path write_test_model(const std::string& name, std::map<std::string, std::string> meta = {},
                                       std::string architecture = kTestArch);

struct Publication {
  int topic = -1;  // 0 /STOI, 1 /SDR, 2 /masa/quality
  float value = 0.0f;
  msg::Quality quality;
  int64_t block_end = 0;
};

class SqaHarness : public rt::MessageSink, public rt::Clock {
 public:
  explicit SqaHarness(size_t capacity = 4096);
  void set(const std::string& name, const std::string& value);
  void configure(bool realtime);  // configure + activate; throws rt::ConfigError
  // One block; `x` is the whole 16 kHz stream (samples past its end are not sent).
  void step(std::span<const float> x);
  void run(std::span<const float> x);  // steps until every sample was sent, plus 4 blocks
  uint64_t counter(const std::string& name) const;
  std::vector<Publication> of_topic(int topic) const;

  rt::TimePoint now() const override { return {clock_}; }
  void publish(int topic_index, const void* message) override;

  std::unique_ptr<rt::Agent> agent;
  rt::Declaration decl;
  std::vector<Publication> got;
  size_t count = 0;
  int64_t block = 0;

 private:
  int64_t clock_ = 0;
  int64_t block_end_ = 0;
  msg::JackAudio message_;
};

}  // namespace masa::test
