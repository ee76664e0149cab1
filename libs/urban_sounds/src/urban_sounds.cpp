#include "masa/urban_sounds/urban_sounds.hpp"

#include <cctype>
#include <stdexcept>
#include <string>

#include "synth_blocks.hpp"

namespace masa::urban {

using detail::Biquad;
using detail::kTwoPi;
using detail::note_envelope;
using detail::OnePole;
using detail::Rng;

namespace {

struct Raw {
  std::vector<double> x;
  std::vector<std::pair<double, double>> activity;
};

// Starting time of the first event: early enough that even a short request holds a sound.
double first_onset(Rng& rng, double duration, double at_most) { return rng.uniform(0.0, std::min(at_most, 0.1 * duration)); }

// The harmonic partials of one pitched source: sum_k amp_k sin(k theta + phi_k), with the
// k-th harmonic's phasor got from the fundamental's by complex multiplication (one sin/cos
// per sample instead of one per partial).
struct Partials {
  std::vector<double> amp, cos_phi, sin_phi;
  double theta = 0.0;
  void init(const std::vector<double>& amps, Rng& rng, double spread) {
    for (double a : amps) {
      amp.push_back(a * (1.0 + rng.uniform(-spread, spread)));
      const double phi = rng.uniform(0.0, kTwoPi);
      cos_phi.push_back(std::cos(phi));
      sin_phi.push_back(std::sin(phi));
    }
  }
  // One sample at fundamental f; partials at or above limit are left out so nothing aliases.
  double next(double f, double fs, double limit) {
    const double c = std::cos(theta), s = std::sin(theta);
    double re = c, im = s, y = 0.0;
    const auto count = std::min(amp.size(), static_cast<size_t>(std::max(0.0, std::ceil(limit / f - 1.0))));
    for (size_t k = 0; k < count; ++k) {
      y += amp[k] * (im * cos_phi[k] + re * sin_phi[k]);
      const double nre = re * c - im * s;
      im = re * s + im * c;
      re = nre;
    }
    theta += kTwoPi * f / fs;
    if (theta > kTwoPi) theta -= kTwoPi;
    return y;
  }
};

// Car horn: a pair (sometimes a triple) of horn units, each a pitched tone with harmonics.
// Fundamentals ~408 and ~498 Hz were fitted so their harmonics fall on the paper's peaks
// (A: 3,4,7,8,9 -> 1224,1632,2856,3264,3672; B: 2..8 -> 996,1494,1992,2490,2989,3487,3985;
// worst misfit 0.65 %); the horn's resonances keep A's 5th and 6th harmonics weak. Pitch
// varies by +-0.7 % between seeds, so every peak stays within 2 %.
Raw car_horn(size_t n, double fs, Rng& rng, const SynthOptions& o) {
  const double duration = static_cast<double>(n) / fs;
  const double pitch = 1.0 + rng.uniform(-0.007, 0.007);
  struct Tone {
    double f, level, vib_rate, vib_phase;
    Partials p;
  };
  std::vector<Tone> tones;
  auto add_tone = [&](double f, double level, const std::vector<double>& amps) {
    Tone t{f * pitch, level, rng.uniform(4.0, 7.0), rng.uniform(0.0, kTwoPi), {}};
    t.p.init(amps, rng, 0.25);
    tones.push_back(std::move(t));
  };
  add_tone(408.0, rng.uniform(0.7, 1.0), {0.5, 0.6, 1.0, 0.9, 0.06, 0.06, 0.5, 0.55, 0.45, 0.03, 0.02, 0.01});
  add_tone(498.1, rng.uniform(0.7, 1.0), {0.5, 1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.45, 0.03, 0.02, 0.01});
  // A treble unit an octave above A (slightly detuned): its 2nd and 4th harmonics reinforce
  // 1630 and 3257 Hz.
  if (rng.chance(0.35)) add_tone(816.0 * 1.002, rng.uniform(0.3, 0.5), {0.6, 0.9, 0.05, 0.6, 0.02});

  struct Honk {
    double t0, len;
  };
  std::vector<Honk> honks;
  double t = first_onset(rng, duration, 0.5);
  while (o.honk_s && t < duration) {
    const double len = rng.uniform(o.honk_s->first, o.honk_s->second);
    honks.push_back({t, len});
    t += len + rng.uniform(0.3, 1.5);
  }
  while (!o.honk_s && t < duration) {
    const int count = rng.integer(1, 3);
    for (int h = 0; h < count; ++h) {
      const double len = rng.chance(0.6) ? rng.uniform(0.12, 0.35) : rng.uniform(0.6, 1.6);
      honks.push_back({t, len});
      t += len + rng.uniform(0.08, 0.3);
    }
    t += rng.uniform(0.6, 2.5);
  }
  const double attack = 0.015, release = 0.04, limit = 0.45 * fs;
  Raw r;
  r.x.assign(n, 0.0);
  for (const auto& h : honks) {
    const auto i0 = static_cast<size_t>(h.t0 * fs);
    const auto i1 = std::min(n, static_cast<size_t>((h.t0 + h.len + release) * fs) + 1);
    for (size_t i = i0; i < i1; ++i) {
      const double ti = static_cast<double>(i) / fs;
      const double g = note_envelope(ti - h.t0, h.len, attack, release);
      double y = 0.0;
      for (auto& tone : tones) {
        const double f = tone.f * (1.0 + 0.0015 * std::sin(kTwoPi * tone.vib_rate * ti + tone.vib_phase));
        y += tone.level * tone.p.next(f, fs, limit);
      }
      r.x[i] += g * y;
    }
    r.activity.emplace_back(h.t0, h.t0 + h.len + release);
  }
  return r;
}

// Siren: an electronic siren's square-ish tone (odd harmonics strong) swept in "wail" cycles
// (3.5-6 s, smooth up and down) and "yelp" cycles (0.18-0.3 s, quick rise, snap back),
// switching between the two modes every few seconds.
Raw siren(size_t n, double fs, Rng& rng) {
  const double lo = rng.uniform(550.0, 800.0);
  const double hi = std::min(lo * rng.uniform(1.9, 2.3), 1800.0);
  Partials p;
  p.init({1.0, 0.25 / 2, 1.0 / 3, 0.25 / 4, 1.0 / 5, 0.25 / 6, 1.0 / 7}, rng, 0.1);
  const double wail_period = rng.uniform(3.5, 6.0), yelp_period = rng.uniform(0.18, 0.3);
  bool wail = rng.chance(0.5);
  double mode_end = wail ? rng.uniform(4.0, 9.0) : rng.uniform(2.0, 5.0);
  double cycle = rng.uniform(0.0, 1.0);
  Raw r;
  r.x.assign(n, 0.0);
  const double limit = 0.45 * fs;
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / fs;
    if (t >= mode_end) {
      wail = !wail;
      mode_end = t + (wail ? rng.uniform(4.0, 9.0) : rng.uniform(2.0, 5.0));
    }
    double shape = 0.0;
    if (wail) {
      shape = 0.5 - 0.5 * std::cos(kTwoPi * cycle);
    } else {
      shape = cycle < 0.85 ? std::sin(0.5 * M_PI * cycle / 0.85) : (1.0 - cycle) / 0.15;
    }
    const double f = lo + (hi - lo) * shape;
    cycle += 1.0 / ((wail ? wail_period : yelp_period) * fs);
    if (cycle >= 1.0) cycle -= 1.0;
    r.x[i] = std::min(1.0, t / 0.05) * p.next(f, fs, limit);
  }
  r.activity.emplace_back(0.0, static_cast<double>(n) / fs);
  return r;
}

// Dog bark: short voiced bursts (80-220 ms) from a harmonic-rich source with a rise-fall
// pitch contour and some breath noise, shaped by three formant resonators; barks come in
// groups of 1-4 at random intervals. The dog's size (pitch, formants) is drawn per seed.
Raw dog_bark(size_t n, double fs, Rng& rng) {
  const double duration = static_cast<double>(n) / fs;
  const double f0 = rng.uniform(350.0, 800.0);
  const double formants[3] = {rng.uniform(600.0, 1100.0), rng.uniform(1500.0, 2600.0), rng.uniform(2800.0, 3800.0)};
  const double q[3] = {4.0, 6.0, 8.0}, gain[3] = {1.0, 0.6, 0.3};
  const double breath = rng.uniform(0.02, 0.06);
  std::vector<double> amps;
  for (int k = 1; k <= 16; ++k) amps.push_back(1.0 / std::pow(k, 0.8));
  const double tail = 0.03, limit = std::min(0.45 * fs, 6000.0);
  Raw r;
  r.x.assign(n, 0.0);
  double t = first_onset(rng, duration, 0.4);
  while (t < duration) {
    const int count = rng.integer(1, 4);
    for (int b = 0; b < count && t < duration; ++b) {
      const double len = rng.uniform(0.08, 0.22), bark_pitch = rng.uniform(0.9, 1.1), level = rng.uniform(0.6, 1.0);
      Partials p;
      p.init(amps, rng, 0.2);
      Biquad res[3] = {Biquad::bandpass(formants[0], q[0], fs), Biquad::bandpass(formants[1], q[1], fs),
                       Biquad::bandpass(formants[2], q[2], fs)};
      OnePole jitter(30.0, fs);
      const auto i0 = static_cast<size_t>(t * fs);
      const auto i1 = std::min(n, static_cast<size_t>((t + len + tail) * fs) + 1);
      for (size_t i = i0; i < i1; ++i) {
        const double tau = (static_cast<double>(i) / fs - t);
        const double u = tau / len;
        const double contour = u < 0.3 ? 0.85 + 0.3 * (u / 0.3) : 1.15 - 0.45 * std::min(1.0, (u - 0.3) / 0.7);
        const double f = f0 * bark_pitch * contour * (1.0 + 0.3 * jitter(0.05 * rng.normal()));
        const double src = p.next(f, fs, limit) / 4.0 + breath * rng.normal();
        double y = 0.15 * src;
        for (int k = 0; k < 3; ++k) y += gain[k] * res[k](src);
        const double env = note_envelope(tau, len, 0.008, tail) * std::exp(-2.0 * std::max(0.0, u - 0.3));
        r.x[i] += level * env * y;
      }
      r.activity.emplace_back(t, t + len + tail);
      t += len + rng.uniform(0.12, 0.35);
    }
    t += rng.uniform(0.6, 2.5);
  }
  return r;
}

// Gun shot: an N-wave and a broadband blast decaying in a few ms, a low "boom", then
// low-passed echoes off nearby surfaces and a reverberant noise tail. Single shots 0.8-3 s
// apart, sometimes a rapid burst.
Raw gun_shot(size_t n, double fs, Rng& rng) {
  const double duration = static_cast<double>(n) / fs;
  const double tau_blast = rng.uniform(0.003, 0.01), cutoff = rng.uniform(4000.0, 9000.0);
  const double boom_f = rng.uniform(80.0, 200.0), boom_tau = rng.uniform(0.02, 0.05);
  const double tail_tau = rng.uniform(0.08, 0.25), tail_level = rng.uniform(0.03, 0.08);
  struct Echo {
    double delay, gain, cutoff;
  };
  std::vector<Echo> echoes(static_cast<size_t>(rng.integer(2, 5)));
  for (auto& e : echoes) {
    e.delay = rng.uniform(0.02, 0.25);
    e.gain = rng.uniform(0.15, 0.45) * std::exp(-e.delay / 0.3);
    e.cutoff = rng.uniform(1500.0, 4000.0);
  }
  double max_delay = 0.0;
  for (const auto& e : echoes) max_delay = std::max(max_delay, e.delay);

  std::vector<double> shots;
  double t = rng.uniform(0.0, std::min(0.6, 0.15 * duration));
  while (t < duration) {
    if (rng.chance(0.25)) {
      const int burst = rng.integer(2, 4);
      for (int k = 0; k < burst; ++k) {
        shots.push_back(t);
        t += rng.uniform(0.1, 0.2);
      }
    } else {
      shots.push_back(t);
    }
    t += rng.uniform(0.8, 3.0);
  }

  const auto len = static_cast<size_t>((max_delay + 5.0 * tail_tau + 0.05) * fs);
  Raw r;
  r.x.assign(n, 0.0);
  std::vector<double> dry(len), wet(len);
  for (double ts : shots) {
    const double level = rng.uniform(0.8, 1.0);
    Biquad lp = Biquad::lowpass(cutoff, 0.707, fs), hp = Biquad::highpass(60.0, 0.707, fs);
    OnePole tail_lp(2000.0, fs);
    for (size_t i = 0; i < len; ++i) {
      const double tt = static_cast<double>(i) / fs;
      double nwave = 0.0;  // the supersonic pressure jump and its rarefaction, 1 ms long
      if (tt < 0.0004) nwave = 3.0;
      else if (tt < 0.001) nwave = -1.5;
      const double blast = rng.normal() * std::exp(-tt / tau_blast) * std::min(1.0, tt / 0.0002);
      const double boom = 0.4 * std::sin(kTwoPi * boom_f * tt) * std::exp(-tt / boom_tau);
      const double tail = tail_level * 3.0 * tail_lp(rng.normal()) * std::exp(-tt / tail_tau) * std::min(1.0, tt / 0.01);
      dry[i] = hp(lp(nwave + blast) + boom + tail);
    }
    wet = dry;
    for (const auto& e : echoes) {
      OnePole elp(e.cutoff, fs);
      const auto d = static_cast<size_t>(e.delay * fs);
      for (size_t i = 0; i + d < len; ++i) wet[i + d] += e.gain * elp(dry[i]);
    }
    // The shot is "on" until it has decayed 40 dB below its peak.
    double peak = 0.0;
    for (double v : wet) peak = std::max(peak, std::abs(v));
    size_t last = 0;
    for (size_t i = 0; i < len; ++i) {
      if (std::abs(wet[i]) > 0.01 * peak) last = i;
    }
    const auto i0 = static_cast<size_t>(ts * fs);
    for (size_t i = 0; i < len && i0 + i < n; ++i) r.x[i0 + i] += level * wet[i];
    r.activity.emplace_back(ts, ts + static_cast<double>(last + 1) / fs);
  }
  return r;
}

// Drilling / jackhammer: pneumatic impacts at 18-28 per second, each a short noise burst
// ringing through metallic resonances plus a body thump, over a motor whine (harmonics of
// 120-300 Hz that sag under each impact and spin down at the end). Runs in sessions of
// 1.5-5 s with pauses.
Raw drilling(size_t n, double fs, Rng& rng) {
  const double duration = static_cast<double>(n) / fs;
  const double rate = rng.uniform(18.0, 28.0), fm = rng.uniform(120.0, 300.0);
  const double ring1 = rng.uniform(1800.0, 3500.0), ring2 = rng.uniform(600.0, 1200.0), thump = rng.uniform(60.0, 120.0);
  const double tau_imp = rng.uniform(0.002, 0.005), motor_level = rng.uniform(0.1, 0.2);
  std::vector<double> amps;
  for (int k = 1; k <= 25; ++k) amps.push_back(1.0 / std::pow(k, 0.7));
  Partials motor;
  motor.init(amps, rng, 0.3);
  Biquad r1 = Biquad::bandpass(ring1, 8.0, fs), r2 = Biquad::bandpass(ring2, 4.0, fs),
         r3 = Biquad::bandpass(thump, 2.0, fs), click_lp = Biquad::lowpass(6000.0, 0.707, fs);

  std::vector<double> excitation(n, 0.0), motor_gain(n, 0.0), motor_freq(n, 0.0);
  Raw r;
  double t = first_onset(rng, duration, 0.3);
  const double spin_up = 0.1, spin_down = 0.25;
  while (t < duration) {
    const double on = rng.uniform(1.5, 5.0);
    const auto i0 = static_cast<size_t>(t * fs);
    const auto i1 = std::min(n, static_cast<size_t>((t + on + spin_down) * fs) + 1);
    for (size_t i = i0; i < i1; ++i) {
      const double tau = static_cast<double>(i) / fs - t;
      double g = 1.0, ff = 1.0;
      if (tau < spin_up) g = tau / spin_up, ff = 0.6 + 0.4 * tau / spin_up;
      if (tau > on) {
        const double d = (tau - on) / spin_down;
        g = std::max(0.0, 1.0 - d);
        ff = 1.0 - 0.5 * d;
      }
      motor_gain[i] = g;
      motor_freq[i] = fm * ff;
    }
    for (double ti = t + 0.5 / rate; ti < t + on; ti += (1.0 / rate) * (1.0 + 0.03 * rng.normal())) {
      const double a = rng.uniform(0.7, 1.0);
      const auto j0 = static_cast<size_t>(ti * fs);
      const auto j1 = std::min(n, j0 + static_cast<size_t>(8.0 * tau_imp * fs));
      for (size_t j = j0; j < j1; ++j) excitation[j] += a * rng.normal() * std::exp(-static_cast<double>(j - j0) / (tau_imp * fs));
    }
    r.activity.emplace_back(t, t + on + spin_down);
    t += on + rng.uniform(0.4, 2.0);
  }
  r.x.assign(n, 0.0);
  double load = 0.0;  // how hard the last impact pulled the motor down
  const double load_decay = std::exp(-1.0 / (0.01 * fs)), limit = std::min(0.45 * fs, 8000.0);
  for (size_t i = 0; i < n; ++i) {
    const double e = excitation[i];
    load = std::max(load * load_decay, std::min(1.0, std::abs(e)));
        // Narrow resonances pass little of the white excitation, hence the gains; the direct
    // (low-passed) click keeps each blow broadband.
    const double impact = 4.0 * r1(e) + 2.0 * r2(e) + 3.0 * r3(e) + 0.3 * click_lp(e);
    const double whine = motor_gain[i] > 0.0 ? motor_level * motor_gain[i] * motor.next(motor_freq[i] * (1.0 - 0.02 * load), fs, limit) / 3.0 : 0.0;
    r.x[i] = impact + whine;
  }
  return r;
}

// Engine idling: combustion pulses at the firing rate (rpm/60 * cylinders/2, e.g. 27 Hz for
// a 4-cylinder at 800 rpm) with per-cylinder imbalance, cycle-to-cycle jitter and slow rpm
// wander, each pulse exciting the block and exhaust resonances; a little valve-train hiss.
Raw engine_idling(size_t n, double fs, Rng& rng) {
  const int cylinders = rng.chance(0.6) ? 4 : (rng.chance(0.6) ? 6 : 8);
  const double rpm = rng.uniform(650.0, 950.0);
  const double firing = rpm / 60.0 * cylinders / 2.0;
  std::vector<double> imbalance(static_cast<size_t>(cylinders));
  for (auto& v : imbalance) v = rng.uniform(0.75, 1.0);
  Biquad body = Biquad::bandpass(rng.uniform(70.0, 140.0), 4.0, fs);
  Biquad exhaust = Biquad::bandpass(rng.uniform(200.0, 450.0), 3.0, fs);
  Biquad lp = Biquad::lowpass(1200.0, 0.707, fs), hiss_hp = Biquad::highpass(500.0, 0.707, fs),
         hiss_lp2 = Biquad::lowpass(2500.0, 0.707, fs);
  OnePole hiss_lp(3000.0, fs);
  const double noise_level = rng.uniform(0.1, 0.2);

  std::vector<double> pulses(n, 0.0), bursts(n, 0.0);
  double t = rng.uniform(0.0, 1.0 / firing), wander = 0.0;
  size_t cyl = 0;
  const auto pulse_len = static_cast<size_t>(rng.uniform(0.004, 0.008) * fs);  // combustion pressure rise
  while (t < static_cast<double>(n) / fs) {
    const double a = imbalance[cyl] * (1.0 + 0.05 * rng.normal());
    const auto i0 = static_cast<size_t>(t * fs);
    for (size_t j = 0; j < pulse_len && i0 + j < n; ++j) pulses[i0 + j] += a * std::sin(M_PI * static_cast<double>(j) / static_cast<double>(pulse_len));
    for (size_t j = 0; j < static_cast<size_t>(0.012 * fs) && i0 + j < n; ++j) {
      bursts[i0 + j] += a * rng.normal() * std::exp(-static_cast<double>(j) / (0.003 * fs));
    }
    wander = std::clamp(0.98 * wander + 0.003 * rng.normal(), -0.04, 0.04);
    t += (1.0 + wander) * (1.0 + 0.015 * rng.normal()) / firing;
    cyl = (cyl + 1) % imbalance.size();
  }
  Raw r;
  r.x.assign(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const double p = pulses[i];
    const double y = lp(body(p) + 0.35 * exhaust(p)) + noise_level * hiss_lp2(hiss_hp(bursts[i])) + 0.01 * hiss_lp(rng.normal());
    r.x[i] = std::min(1.0, static_cast<double>(i) / (0.05 * fs)) * y;
  }
  r.activity.emplace_back(0.0, static_cast<double>(n) / fs);
  return r;
}

uint64_t mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

}  // namespace

std::optional<UrbanClass> parse_class(std::string_view s) {
  std::string k;
  for (char ch : s) k += ch == '-' ? '_' : static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  for (UrbanClass c : all_classes()) {
    if (k == to_string(c)) return c;
  }
  return std::nullopt;
}

const char* to_string(UrbanClass c) {
  switch (c) {
    case UrbanClass::car_horn: return "car_horn";
    case UrbanClass::siren: return "siren";
    case UrbanClass::dog_bark: return "dog_bark";
    case UrbanClass::gun_shot: return "gun_shot";
    case UrbanClass::drilling: return "drilling";
    case UrbanClass::engine_idling: return "engine_idling";
  }
  return "unknown";
}

std::vector<UrbanClass> all_classes() {
  return {UrbanClass::car_horn, UrbanClass::siren,    UrbanClass::dog_bark,
          UrbanClass::gun_shot, UrbanClass::drilling, UrbanClass::engine_idling};
}

const char* class_names() { return "car_horn, siren, dog_bark, gun_shot, drilling, engine_idling"; }

UrbanSignal synthesize(UrbanClass c, double duration_s, int sample_rate, uint64_t seed, const SynthOptions& options) {
  if (!std::isfinite(duration_s) || duration_s < 0.0) {
    throw std::invalid_argument("urban sounds: duration_s must be a finite number >= 0, got " + std::to_string(duration_s));
  }
  if (sample_rate < 8000 || sample_rate > 384000) {
    throw std::invalid_argument("urban sounds: sample_rate must be in [8000, 384000] Hz, got " + std::to_string(sample_rate));
  }
  if (options.honk_s) {
    if (c != UrbanClass::car_horn) throw std::invalid_argument(std::string("urban sounds: honk_s applies to car_horn only, not ") + to_string(c));
    const auto [a, b] = *options.honk_s;
    if (!(a >= 0.05 && b <= 30.0 && a <= b))
      throw std::invalid_argument("urban sounds: honk_s must be [min, max] seconds with 0.05 <= min <= max <= 30");
  }
  const auto n = static_cast<size_t>(std::llround(duration_s * sample_rate));
  const auto fs = static_cast<double>(sample_rate);
  Rng rng(mix(seed ^ mix(static_cast<uint64_t>(c) + 1)));
  Raw r;
  switch (c) {
    case UrbanClass::car_horn: r = car_horn(n, fs, rng, options); break;
    case UrbanClass::siren: r = siren(n, fs, rng); break;
    case UrbanClass::dog_bark: r = dog_bark(n, fs, rng); break;
    case UrbanClass::gun_shot: r = gun_shot(n, fs, rng); break;
    case UrbanClass::drilling: r = drilling(n, fs, rng); break;
    case UrbanClass::engine_idling: r = engine_idling(n, fs, rng); break;
  }
  double peak = 0.0;
  for (double v : r.x) peak = std::max(peak, std::abs(v));
  const double g = peak > 0.0 ? 0.5 / peak : 0.0;
  UrbanSignal out;
  out.samples.resize(n);
  for (size_t i = 0; i < n; ++i) out.samples[i] = static_cast<float>(r.x[i] * g);
  out.activity = detail::tidy(std::move(r.activity), static_cast<double>(n) / fs);
  return out;
}

}  // namespace masa::urban
