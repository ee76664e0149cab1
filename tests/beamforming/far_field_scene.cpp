#include "far_field_scene.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <stdexcept>

#include "masa/core/angles.hpp"
#include "masa/dsp/real_fft.hpp"
#include "masa/dsp/resampler.hpp"
#include "masa/messages/messages.hpp"
#include "masa/speech_corpus/speech_corpus.hpp"

namespace masa::test {

Channels far_field(const ArrayGeometry& array, std::span<const float> source, double azimuth_deg, double rate, int pad) {
  const size_t n = source.size() + 2 * static_cast<size_t>(pad);
  size_t L = 1;
  while (L < n) L <<= 1;
  masa::dsp::RealFftDouble fft(L);
  std::fill(fft.time(), fft.time() + L, 0.0);
  for (size_t i = 0; i < source.size(); ++i) fft.time()[static_cast<size_t>(pad) + i] = source[i];
  const size_t B = L / 2 + 1;
  fft.forward();
  const std::vector<std::complex<double>> spec(fft.freq(), fft.freq() + B);
  std::complex<double>* shifted = fft.freq();
  const double* out = fft.time();
  Channels result(static_cast<size_t>(array.mic_count()), std::vector<float>(n));
  for (int m = 0; m < array.mic_count(); ++m) {
    const double t = array.arrival_time(m, azimuth_deg);
    for (size_t k = 0; k < B; ++k) {
      const double f = static_cast<double>(k) * rate / static_cast<double>(L);
      shifted[k] = spec[k] * std::polar(1.0, -2.0 * kPi * f * t);
    }
    shifted[B - 1] = 0.0;  // a fractional delay of the Nyquist bin is not real
    fft.inverse();
    for (size_t i = 0; i < n; ++i) result[static_cast<size_t>(m)][i] = static_cast<float>(out[i] / static_cast<double>(L));
  }
  return result;
}

std::vector<float> band_limited(std::span<const float> x, double rate, double f_lo, double f_hi) {
  const size_t L = x.size();
  masa::dsp::RealFftDouble fft(L);
  std::copy(x.begin(), x.end(), fft.time());
  fft.forward();
  std::complex<double>* spec = fft.freq();
  for (size_t k = 0; k < fft.bins(); ++k) {
    const double f = static_cast<double>(k) * rate / static_cast<double>(L);
    if (f < f_lo || f > f_hi) spec[k] = 0.0;
  }
  fft.inverse();
  const double* out = fft.time();
  std::vector<float> y(L);
  for (size_t i = 0; i < L; ++i) y[i] = static_cast<float>(out[i] / static_cast<double>(L));
  return y;
}

Channels mix(std::span<const Channels> parts) {
  Channels out = parts.front();
  for (size_t p = 1; p < parts.size(); ++p) {
    for (size_t c = 0; c < out.size(); ++c) {
      const auto& x = parts[p][c];
      if (x.size() > out[c].size()) out[c].resize(x.size(), 0.0f);
      for (size_t i = 0; i < x.size(); ++i) out[c][i] += x[i];
    }
  }
  return out;
}

double rms(std::span<const float> x) {
  double s = 0.0;
  for (float v : x) s += static_cast<double>(v) * v;
  return x.empty() ? 0.0 : std::sqrt(s / static_cast<double>(x.size()));
}

static void scale_to_rms(std::vector<float>& x, double target) {
  const double r = rms(x);
  if (r <= 0.0) return;
  for (float& v : x) v = static_cast<float>(v * target / r);
}

std::vector<float> asterisk_speech(const std::string& language, const std::vector<std::string>& prompts, double level,
                                   double gap_s) {
  // The voice's own folder, as the corpus finds it (the language links need a recommended
  // package that setup.sh does not install).
  const speech::SpeechCorpus corpus;
  const auto files = corpus.prompt_files(language);
  std::vector<float> speech16;
  for (const auto& p : prompts) {
    const auto it = std::find_if(files.begin(), files.end(), [&](const auto& f) { return f.stem() == p; });
    if (it == files.end()) throw std::runtime_error("asterisk voice " + language + " has no prompt " + p);
    const auto x = speech::SpeechCorpus::decode_file(*it);
    speech16.insert(speech16.end(), x.begin(), x.end());
    speech16.insert(speech16.end(), static_cast<size_t>(gap_s * 16000), 0.0f);
  }
  auto speech = dsp::resample(speech16, 16000.0, 48000.0);
  scale_to_rms(speech, level);
  return speech;
}

std::vector<float> synthetic_talker(double seconds, double f0, uint32_t seed, double level) {
  const double fs = 48000.0;
  const size_t n = static_cast<size_t>(seconds * fs);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<float> x(n, 0.0f);
  // Syllables of 120-280 ms, a fifth of them silent; each gets its own vowel (formants).
  double t0 = 0.0;
  double phase = 0.0;
  size_t i = 0;
  while (i < n) {
    const double dur = 0.12 + 0.16 * u(rng);
    const bool voiced = u(rng) > 0.2;
    const double F1 = 300 + 500 * u(rng), F2 = 900 + 1400 * u(rng), F3 = 2300 + 900 * u(rng);
    const double glide = (u(rng) - 0.5) * 0.3;
    const size_t len = static_cast<size_t>(dur * fs);
    for (size_t j = 0; j < len && i < n; ++j, ++i) {
      const double t = static_cast<double>(i) / fs;
      const double s = static_cast<double>(j) / static_cast<double>(len);
      const double f = f0 * (1.0 + glide * s + 0.03 * std::sin(2 * kPi * 5.0 * t));
      phase += 2 * kPi * f / fs;
      if (!voiced) continue;
      const double env = std::pow(std::sin(kPi * s), 2.0);
      double v = 0.0;
      for (int h = 1; h * f < 7000.0; ++h) {
        const double fh = h * f;
        auto peak = [&](double F, double bw) { return 1.0 / (1.0 + std::pow((fh - F) / bw, 2.0)); };
        const double a = (peak(F1, 90) + 0.5 * peak(F2, 120) + 0.25 * peak(F3, 180) + 0.02) / std::sqrt(static_cast<double>(h));
        v += a * std::sin(h * phase);
      }
      x[i] = static_cast<float>(env * v);
    }
    t0 += dur;
  }
  scale_to_rms(x, level);
  return x;
}

double si_sdr_db(std::span<const float> estimate, std::span<const float> reference) {
  double er = 0.0, rr = 0.0;
  const size_t n = std::min(estimate.size(), reference.size());
  for (size_t i = 0; i < n; ++i) {
    er += static_cast<double>(estimate[i]) * reference[i];
    rr += static_cast<double>(reference[i]) * reference[i];
  }
  const double alpha = rr > 0 ? er / rr : 0.0;
  double st = 0.0, se = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double t = alpha * reference[i];
    const double e = estimate[i] - t;
    st += t * t;
    se += e * e;
  }
  return 10.0 * std::log10(st / std::max(se, 1e-300));
}

double error_db(std::span<const float> a, std::span<const float> b) {
  double se = 0.0, sb = 0.0;
  const size_t n = std::min(a.size(), b.size());
  for (size_t i = 0; i < n; ++i) {
    const double e = static_cast<double>(a[i]) - b[i];
    se += e * e;
    sb += static_cast<double>(b[i]) * b[i];
  }
  return 10.0 * std::log10(std::max(se, 1e-300) / std::max(sb, 1e-300));
}

AgentDriver::AgentDriver(const std::string& type, int input_channels, const ArrayGeometry* array,
                         const std::vector<std::pair<std::string, std::string>>& params) {
  host_ = rt::make_declared_agent(type);
  if (!host_) throw std::runtime_error("unknown agent " + type);
  for (const auto& [k, v] : params) host_->set_param(k, v, "test");
  auto& d = host_->declaration();
  for (auto& in : d.inputs()) {
    in->allocate(input_channels);
    in->mark_connected();
  }
  for (auto& out : d.outputs()) out->allocate(out->spec().channels > 0 ? out->spec().channels : input_channels);
  host_->agent().attach_clock(this);
  int i = 0;
  for (auto& p : d.publishers()) p->bind(this, i++, p->topic());
  rt::ConfigureContext ctx;
  ctx.instance_name = type;
  ctx.array = array;
  host_->agent().configure(ctx);
  host_->agent().activate();
}

void AgentDriver::publish(int topic_index, const void* message) {
  const auto& p = *host_->declaration().publishers()[static_cast<size_t>(topic_index)];
  if (std::strcmp(p.ros_type(), msg::JackAudio::kRosType) != 0) return;  // no std::string: this runs inside process()
  const auto& m = *static_cast<const msg::JackAudio*>(message);
  const size_t ch = p.topic() == "/jackaudiostereo" ? 2 : 1;
  if (stream.empty()) stream.resize(ch);
  for (size_t i = 0; i < m.data.size(); ++i) stream[i % ch].push_back(m.data[i]);
  stamps.push_back(msg::time_to_sample_clock(m.header.stamp));
  sizes.push_back(m.size);
}

void AgentDriver::send_theta(float theta_deg) {
  msg::Float32 m;
  m.data = theta_deg;
  for (auto& s : host_->declaration().subscriptions()) {
    if (s->topic() == "/theta") s->deliver(&m, rt::MessageInfo{now(), now(), 0});
  }
}

void AgentDriver::step(std::span<const float* const> input) {
  auto& d = host_->declaration();
  auto& in = *d.inputs().front();
  for (int c = 0; c < in.channels(); ++c) std::copy_n(input[static_cast<size_t>(c)], 1024, in.writable(c).data());
  in.set_frames(1024);
  for (auto& out : d.outputs()) out->set_frames(1024);
  host_->agent().process(rt::Block{now(), 1024});
  ++block_;
}

std::vector<std::vector<float>> AgentDriver::run(const Channels& input) {
  auto& d = host_->declaration();
  const size_t n = input.front().size();
  const size_t blocks = (n + 1023) / 1024;
  std::vector<std::vector<float>> outs(d.outputs().size());
  Channels block(input.size(), std::vector<float>(1024));
  std::vector<const float*> ptrs(input.size());
  for (size_t b = 0; b < blocks; ++b) {
    for (size_t c = 0; c < input.size(); ++c) {
      for (size_t i = 0; i < 1024; ++i) {
        const size_t k = b * 1024 + i;
        block[c][i] = k < n ? input[c][k] : 0.0f;
      }
      ptrs[c] = block[c].data();
    }
    step(ptrs);
    for (size_t o = 0; o < outs.size(); ++o) {
      auto x = static_cast<const rt::AudioOutput&>(*d.outputs()[o]).channel(0);
      outs[o].insert(outs[o].end(), x.begin(), x.end());
    }
  }
  return outs;
}

const rt::AudioOutput& AgentDriver::output(const std::string& name) {
  auto* o = host_->find_output(name);
  if (o == nullptr) throw std::runtime_error("no output " + name);
  return *o;
}

}  // namespace masa::test
