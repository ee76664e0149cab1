#include "doaopt_test_agents.hpp"

#include <cmath>
#include <limits>

#include "masa/core/angles.hpp"

namespace masa::doaopt::test {

void DoaSource::declare(rt::Declaration& d) {
  d.doc("test: publishes fixed DOAs on /theta_est");
  pub = &d.publisher<msg::DOA>("/theta_est", "fixed DOAs");
  d.param("doa", &doa, "first DOA").unit("deg").range(-1000, 1000);
  d.param("confidence", &confidence, "its confidence").range(-1000, 1000);
  d.param("rate", &rate, "messages per second").unit("Hz").range(0.1, 100);
  timer = &d.timer("send", "publishes the DOAs", 1.0 / rate, [this](rt::TimePoint now) {
    if (silent) return;
    msg::DOA m;
    m.doas.push_back(static_cast<float>(doa));
    m.confs.push_back(static_cast<float>(confidence));
    if (two) {
      m.doas.push_back(static_cast<float>(doa2));
      m.confs.push_back(static_cast<float>(confidence2));
    }
    m.size = static_cast<uint16_t>(m.doas.size());
    m.header = now.header();
    pub->publish(m);
    ++sent;
  });
}

void DoaSource::configure(const rt::ConfigureContext&) { timer->set_period(1.0 / rate); }

void QualityLandscape::declare(rt::Declaration& d) {
  d.doc("test: quality of the steered direction");
  stoi = &d.publisher<msg::Float32>("/STOI", "quality (stoi)");
  sdr = &d.publisher<msg::Float32>("/SDR", "quality (sdr)");
  d.subscribe<msg::Float32>("/theta", "steering", [this](const msg::Float32& m, const rt::MessageInfo& info) {
    have_theta = true;
    last_theta = m.data;
    thetas.push_back(m.data);
    theta_samples.push_back(info.delivered.sample);
  });
  d.param("peak_doa", &peak_doa, "direction of the best quality").unit("deg").range(-180, 180);
  d.param("peak", &peak, "quality at the peak").range(-1000, 1000);
  d.param("floor", &floor, "quality far away").range(-1000, 1000);
  d.param("width", &width, "peak width").unit("deg").range(0.1, 180);
  d.param("hop", &hop, "time between quality samples").unit("s").range(0.01, 60);
  d.param("topic", &topic, "which topic").choices({"stoi", "sdr"});
  timer = &d.timer("send", "publishes the quality", hop, [this](rt::TimePoint) {
    if (!have_theta && !always) return;
    const double e = angular_difference(last_theta, peak_doa);
    msg::Float32 m;
    m.data = send_nan ? std::numeric_limits<float>::quiet_NaN()
                      : static_cast<float>(floor + (peak - floor) * std::exp(-0.5 * (e / width) * (e / width)));
    (topic == "sdr" ? sdr : stoi)->publish(m);
  });
}

void QualityLandscape::configure(const rt::ConfigureContext&) {
  timer->set_period(hop);
  thetas.reserve(1 << 16);
  theta_samples.reserve(1 << 16);
}

}  // namespace masa::doaopt::test

MASA_REGISTER_AGENT(masa::doaopt::test::DoaSource, "test_doaopt_source")
MASA_REGISTER_AGENT(masa::doaopt::test::QualityLandscape, "test_doaopt_landscape")
