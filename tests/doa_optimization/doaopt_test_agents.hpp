#pragma once
// Test-only agents around the doaoptimizer: a soundloc stand-in that publishes /theta_est and a
// quality landscape that answers /theta with /STOI or /SDR. Registered as "test_doaopt_source"
// and "test_doaopt_landscape". Tests may change the public fields between executor steps.
#include <vector>

#include "masa/runtime/registry.hpp"

namespace masa::doaopt::test {

// Publishes one /theta_est message every 1/rate seconds: doas = [doa (, doa2)], confs =
// [confidence (, confidence2)]. Nothing while `silent`.
class DoaSource : public rt::Agent {
 public:
  void declare(rt::Declaration& d) override;
  void configure(const rt::ConfigureContext&) override;
  double doa = 10.0, confidence = 8.0;
  double doa2 = 0.0, confidence2 = 0.0;
  bool two = false;
  bool silent = false;
  double rate = 5.0;
  rt::Timer* timer = nullptr;
  rt::Publisher<msg::DOA>* pub = nullptr;
  long sent = 0;
};

// Every `hop` seconds publishes the quality of the last θ received on /theta:
// floor + (peak − floor)·exp(−e²/(2·width²)), e = θ − peak_doa (nothing before the first θ,
// unless `always`). `topic` stoi → /STOI, sdr → /SDR. Records every θ received.
class QualityLandscape : public rt::Agent {
 public:
  void declare(rt::Declaration& d) override;
  void configure(const rt::ConfigureContext&) override;
  double peak_doa = 0.0, peak = 0.88, floor = 0.72, width = 10.0;
  double hop = 1.5;
  std::string topic = "stoi";
  bool always = false;
  bool send_nan = false;  // publish NaN instead of the quality
  rt::Timer* timer = nullptr;
  rt::Publisher<msg::Float32>* stoi = nullptr;
  rt::Publisher<msg::Float32>* sdr = nullptr;
  std::vector<float> thetas;          // every θ received (reserved in configure)
  std::vector<int64_t> theta_samples; // when
  bool have_theta = false;
  float last_theta = 0.0f;
};

}  // namespace masa::doaopt::test
