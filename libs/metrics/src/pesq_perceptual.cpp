// PESQ's perceptual model: Bark power of 32 ms Hann frames (hop 16 ms) of both signals, the
// degraded frame read at its utterance's delay; compensation of the reference for the system's
// frequency response and of the degraded signal for its short-term gain; loudness; symmetric and
// asymmetric disturbance per frame; re-alignment of bad intervals; Lp aggregation.
#include <algorithm>
#include <cmath>

#include "fft_plan.hpp"
#include "pesq_internal.hpp"

namespace masa::metrics::pesq_internal {

namespace {

constexpr double kSilenceSum = 500.0;        // |x| summed over 5 samples below this is leading/trailing silence
constexpr double kSilentFramePower = 1e7;    // a reference frame with less audible power is silent
constexpr double kBadFrame = 30.0;           // symmetric disturbance of a badly aligned frame
constexpr long kMinBadFrames = 5;            // shortest bad interval that is re-aligned
constexpr double kMaxFrameDisturbance = 45.0;
constexpr int kFramesPerSyllable = 20;       // the split-second interval of the first Lp stage
const double kRatioOfWeight3 = std::pow(3.0, 1.0 / 1.2);    // power ratio whose asymmetry weight is 3
const double kRatioOfWeight12 = std::pow(12.0, 1.0 / 1.2);  // ... and 12

// Bark powers of frames, frame-major (in a caller's buffer).
struct Spectrogram {
  long bands = 0;
  std::vector<double>& p;
  double* frame(long f) { return p.data() + f * bands; }
  const double* frame(long f) const { return p.data() + f * bands; }
};

// Hann-windowed frame -> band powers.
class FrameAnalyser {
 public:
  FrameAnalyser(const BandModel& m, long n)
      : model_(m), fft_(cached_fft(n, kAnalyserSlot)), window_(static_cast<size_t>(n)), bins_(static_cast<size_t>(n / 2)) {
    for (long i = 0; i < n; ++i) window_[i] = 0.5 * (1.0 - std::cos(2.0 * M_PI * static_cast<double>(i) / n));
  }
  void operator()(const double* x, double* bands) {
    const long n = static_cast<long>(window_.size());
    for (long i = 0; i < n; ++i) fft_.time()[i] = x[i] * window_[i];
    fft_.forward();
    for (long k = 0; k < n / 2; ++k) bins_[k] = std::norm(fft_.freq()[k]);
    model_.power(bins_.data(), bands);
  }

 private:
  const BandModel& model_;
  detail::RealFft& fft_;
  std::vector<double> window_, bins_;
};

// Power of the bands above band 0 that exceed `factor` times their hearing threshold.
double audible_power(const double* p, const BandModel& m, double factor) {
  double sum = 0.0;
  for (size_t b = 1; b < m.bands(); ++b)
    if (p[b] > factor * m.table.threshold[b]) sum += p[b];
  return sum;
}

// The delay of the utterance that governs reference sample `pos` (the last one starting at or
// before it; the first before any).
long delay_at(long pos, const std::vector<Utterance>& u, const Layout& l) {
  for (size_t i = u.size(); i-- > 0;)
    if (u[i].start * l.window <= pos) return u[i].delay;
  return u.front().delay;
}

// The frames scored: from the reference's first to its last non-silent samples.
struct FrameRange {
  long first = 0, last = 0;
};
FrameRange scored_frames(const Padded& ref, const Layout& l) {
  const long half = l.frame / 2;
  const long limit = ref.span / 2;
  auto quiet = [&](long at) {
    double sum = 0.0;
    for (long i = 0; i < 5; ++i) sum += std::fabs(ref.x[at + i]);
    return sum < kSilenceSum;
  };
  long lead = 0;
  while (lead < limit && quiet(l.lead + lead)) ++lead;
  long trail = 0;
  const long end = ref.span - l.lead + l.tail - 1;  // the last sample of the tail
  while (trail < limit && quiet(end - trail - 4)) ++trail;
  return {lead / half, (ref.span - 2 * l.lead + l.tail - trail) / half - 1};
}

// Scales every reference band by the ratio of the degraded to the reference band power, averaged
// over the audible parts of non-silent frames (clipped to +-20 dB): the model forgives a linear
// frequency response.
void compensate_frequency_response(Spectrogram& ref, const Spectrogram& deg, const std::vector<bool>& silent,
                                   long nominal_frames, const BandModel& m) {
  const long frames = static_cast<long>(silent.size());
  for (long b = 0; b < ref.bands; ++b) {
    const double audible = 100.0 * m.table.threshold[b];
    double sum_ref = 0.0, sum_deg = 0.0;
    for (long f = 0; f < frames; ++f) {
      if (silent[f]) continue;
      if (ref.frame(f)[b] > audible) sum_ref += ref.frame(f)[b];
      if (deg.frame(f)[b] > audible) sum_deg += deg.frame(f)[b];
    }
    const double avg_ref = sum_ref / static_cast<double>(nominal_frames);
    const double avg_deg = sum_deg / static_cast<double>(nominal_frames);
    const double ratio = std::clamp((avg_deg + 1000.0) / (avg_ref + 1000.0), 0.01, 100.0);
    for (long f = 0; f < frames; ++f) ref.frame(f)[b] *= ratio;
  }
}

// Scales degraded frames [first, last) to the reference's audible power, smoothed over time
// (restarting at `first`) and limited to [3e-4, 5]: the model forgives slow gain changes.
void compensate_gain(const Spectrogram& ref, Spectrogram& deg, long first, long last, const BandModel& m) {
  double previous = 1.0;
  for (long f = first; f < last; ++f) {
    double scale = (audible_power(ref.frame(f), m, 1.0) + 5e3) / (audible_power(deg.frame(f), m, 1.0) + 5e3);
    if (f > 0) scale = 0.2 * previous + 0.8 * scale;
    previous = scale;
    scale = std::clamp(scale, 3e-4, 5.0);
    for (long b = 0; b < deg.bands; ++b) deg.frame(f)[b] *= scale;
  }
}

struct Disturbance {
  double sym = 0.0, asym = 0.0;
};

// A frame's disturbances from the two loudness densities: their difference less a deadzone of a
// quarter of the smaller one; its L2 norm over the bands (weighted by width) is the symmetric
// disturbance; weighted by the asymmetry of the powers (added components weigh up to 12 times,
// below a ratio of 3 nothing) its L1 norm is the asymmetric one.
class DisturbanceModel {
 public:
  explicit DisturbanceModel(const BandModel& m) : m_(m), lr_(m.bands()), ld_(m.bands()) {
    for (size_t b = 1; b < m.bands(); ++b) total_width_ += m.table.width_bark[b];
  }
  Disturbance operator()(const double* ref, const double* deg) {
    m_.loudness(ref, lr_.data());
    m_.loudness(deg, ld_.data());
    double sym = 0.0, asym = 0.0;
    for (size_t b = 1; b < m_.bands(); ++b) {
      const double dead = 0.25 * std::min(lr_[b], ld_[b]);
      double d = ld_[b] - lr_[b];
      d = d > dead ? d - dead : (d < -dead ? d + dead : 0.0);
      const double w = m_.table.width_bark[b];
      sym += (d * w) * (d * w);
      // h = ratio^1.2 is 0 below 3 and 12 above 12; the ratio's bounds spare the power elsewhere.
      const double ratio = (deg[b] + 50.0) / (ref[b] + 50.0);
      const double h = ratio < kRatioOfWeight3 ? 0.0 : (ratio > kRatioOfWeight12 ? 12.0 : std::pow(ratio, 1.2));
      asym += std::fabs(d * h) * w;
    }
    return {std::sqrt(sym / total_width_) * total_width_, asym};
  }

 private:
  const BandModel& m_;
  std::vector<double> lr_, ld_;
  double total_width_ = 0.0;
};

// Frames where the delay drops by more than half a frame (degraded samples are skipped) are
// not scored.
void clear_delay_drops(std::vector<Disturbance>& d, const std::vector<Utterance>& u, long last_frame,
                       const Layout& l) {
  const long half = l.frame / 2;
  for (size_t i = 1; i < u.size(); ++i) {
    long first = (u[i].start * l.window - l.lead + u[i].delay) / half;
    const long prev_end = (u[i - 1].end * l.window - l.lead + u[i - 1].delay) / half;
    first = std::max(std::min(first, prev_end), 0L);
    const long jump = u[i].delay - u[i - 1].delay;
    if (jump >= -half) continue;
    const long last = (u[i].start * l.window - l.lead + std::labs(jump)) / half + 1;
    for (long f = first; f <= last && f < last_frame; ++f) d[f] = {};
  }
}

// Normalised correlation of |x| and |y| over lags [-range, range) (y later by the lag); the lag
// of the largest and its value.
std::pair<long, double> magnitude_lag(const std::vector<double>& x, const std::vector<double>& y, long range) {
  const long n = static_cast<long>(x.size());
  const long m = next_pow2(2 * n);
  double ex = 0.0, ey = 0.0;
  for (long i = 0; i < n; ++i) ex += x[i] * x[i], ey += y[i] * y[i];
  // The standard skips nearly silent stretches (power per transform sample at most 1e-6).
  if (ex / static_cast<double>(m) <= 1e-6 || ey / static_cast<double>(m) <= 1e-6) return {0, 0.0};
  detail::RealFft& a = cached_fft(m, kMagnitudeSlot);
  detail::RealFft& b = cached_fft(m, kMagnitudeSlot + 1);
  for (long i = 0; i < m; ++i) {
    a.time()[i] = i < n ? std::fabs(x[i]) : 0.0;
    b.time()[i] = i < n ? std::fabs(y[i]) : 0.0;
  }
  a.forward();
  b.forward();
  for (long k = 0; k <= m / 2; ++k) a.freq()[k] = std::conj(a.freq()[k]) * b.freq()[k] / static_cast<double>(m);
  a.inverse();
  const double norm = std::sqrt(ex * ey);
  long best_lag = 0;
  double best = 0.0;
  for (long lag = -range; lag < range; ++lag) {
    const double c = std::fabs(a.time()[lag < 0 ? lag + m : lag]) / norm;
    if (c > best) best = c, best_lag = lag;
  }
  return {best_lag, best};
}

struct BadInterval {
  long first = 0, end = 0;  // frames [first, end)
};

// Runs of at least 5 frames whose symmetric disturbance exceeds 30 (after a closing over +-2
// frames), not counting frame 0.
std::vector<BadInterval> bad_intervals(const std::vector<Disturbance>& d, long last_frame) {
  const long n = last_frame + 1;
  std::vector<char> bad(n, 0), smeared(n, 0);
  for (long f = 1; f < n; ++f) bad[f] = d[f].sym > kBadFrame;
  for (long f = 2; f < last_frame - 2; ++f) {
    const char left = std::max({bad[f - 2], bad[f - 1], bad[f]});
    const char right = std::max({bad[f], bad[f + 1], bad[f + 2]});
    smeared[f] = std::min(left, right);
  }
  std::vector<BadInterval> out;
  for (long f = 0; f < n;) {
    while (f < n && !smeared[f]) ++f;
    if (f >= n) break;
    const long first = f;
    while (f < n && smeared[f]) ++f;
    if (f < n && f - first >= kMinBadFrames) out.push_back({first, f});
  }
  return out;
}

// The degraded signal read at the utterances' delays, clamped to the signal (into out).
void delay_compensated(const Padded& deg, const std::vector<Utterance>& u, const Layout& l, std::vector<double>& out) {
  const long n = static_cast<long>(deg.x.size());
  out.assign(static_cast<size_t>(n), 0.0);
  // Utterance i governs [its start, the next one's start); the first also everything before it.
  for (size_t i = 0; i < u.size(); ++i) {
    const long from = i == 0 ? l.lead : std::max(u[i].start * l.window, l.lead);
    const long to = i + 1 < u.size() ? std::min(u[i + 1].start * l.window, n - l.lead) : n - l.lead;
    for (long k = from; k < to; ++k) out[k] = deg.x[std::clamp(k + u[i].delay, l.lead, n - l.lead - 1)];
  }
}

// Re-aligns each bad interval by the waveform-magnitude correlation (within 4 frames), and keeps
// for each of its frames the smaller disturbance of the two alignments.
void realign_bad_intervals(const Padded& ref, const Padded& deg, const std::vector<Utterance>& u,
                           const Spectrogram& ref_p, Spectrogram& deg_p, std::vector<Disturbance>& d, long last_frame,
                           const BandModel& m, const Layout& l, ModelBuffers& buf) {
  const auto intervals = bad_intervals(d, last_frame);
  if (intervals.empty()) return;
  const long half = l.frame / 2;
  const long range = 4 * l.frame;
  delay_compensated(deg, u, l, buf.aligned);
  const std::vector<double>& aligned = buf.aligned;
  std::vector<double>& realigned = buf.realigned;
  realigned.assign(aligned.begin(), aligned.end());
  for (const BadInterval& iv : intervals) {
    const long first_sample = iv.first * half + l.lead;
    const long end_sample = iv.end * half + l.frame + l.lead;
    const long len = end_sample - first_sample;
    std::vector<double> r(static_cast<size_t>(2 * range + len), 0.0), g(r.size());
    for (long i = 0; i < len; ++i) r[range + i] = ref.x[first_sample + i];
    const long last_valid = ref.span - l.lead + l.tail - 1;
    for (long i = 0; i < static_cast<long>(g.size()); ++i)
      g[i] = aligned[std::clamp(first_sample - range + i, l.lead, last_valid)];
    auto [lag, corr] = magnitude_lag(r, g, range);
    if (corr < 0.5) lag = 0;
    for (long i = first_sample; i < end_sample; ++i) realigned[i] = aligned[std::clamp(i + lag, 0L, ref.span - 1)];
  }
  FrameAnalyser analyse(m, l.frame);
  DisturbanceModel disturbance(m);
  for (const BadInterval& iv : intervals) {
    const long end = std::min(iv.end, last_frame);
    for (long f = iv.first; f < end; ++f) analyse(realigned.data() + l.lead + f * half, deg_p.frame(f));
    compensate_gain(ref_p, deg_p, iv.first, end, m);
    for (long f = iv.first; f < end; ++f) {
      const Disturbance again = disturbance(ref_p.frame(f), deg_p.frame(f));
      d[f].sym = std::min(d[f].sym, again.sym);
      d[f].asym = std::min(d[f].asym, again.asym);
    }
  }
}

// Lp over split-second intervals (20 frames, half overlapping; power p_interval, a short interval
// at the end still divided by 20), then over the intervals (power p_time, weighted).
double interval_norm(const std::vector<double>& d, const std::vector<double>& weight, FrameRange r, double p_interval,
                     double p_time) {
  double sum = 0.0, total_weight = 0.0;
  for (long s = r.first; s <= r.last; s += kFramesPerSyllable / 2) {
    double acc = 0.0;
    for (long f = s; f < s + kFramesPerSyllable && f <= r.last; ++f) acc += std::pow(d[f], p_interval);
    const double v = std::pow(acc / kFramesPerSyllable, 1.0 / p_interval);
    // The weight of an interval is the time weight of its offset from the first scored frame.
    const double w = weight[s - r.first];
    sum += std::pow(w * v, p_time);
    total_weight += std::pow(w, p_time);
  }
  return std::pow(sum / total_weight, 1.0 / p_time);
}

}  // namespace

double perceptual_score(const Padded& ref, const Padded& deg, const std::vector<Utterance>& u, const Layout& l,
                        ModelBuffers& buf) {
  const BandModel& m = band_model(l.rate);
  const long half = l.frame / 2;
  const long bands = static_cast<long>(m.bands());
  const FrameRange scored = scored_frames(ref, l);
  const long last = scored.last;
  const long frames = last + 1;
  if (frames <= 0 || scored.first > last) throw MetricError("pesq: the reference has no frames to score");

  // Bark power of every frame from the start; the degraded frame at its utterance's delay, or
  // silence where that falls outside the signal.
  buf.ref_power.assign(static_cast<size_t>(frames * bands), 0.0);
  buf.deg_power.assign(static_cast<size_t>(frames * bands), 0.0);
  Spectrogram ref_p{bands, buf.ref_power};
  Spectrogram deg_p{bands, buf.deg_power};
  std::vector<bool> silent(static_cast<size_t>(frames));
  FrameAnalyser analyse(m, l.frame);
  const long readable = ref.span + l.tail;
  for (long f = 0; f < frames; ++f) {
    const long r = l.lead + f * half;
    const long d = r + delay_at(r, u, l);
    analyse(ref.x.data() + r, ref_p.frame(f));
    if (d > 0 && d + l.frame < readable) analyse(deg.x.data() + d, deg_p.frame(f));
    silent[f] = audible_power(ref_p.frame(f), m, 100.0) < kSilentFramePower;
  }

  const long nominal_frames = (ref.span - 2 * l.lead + l.tail) / half - 1;
  compensate_frequency_response(ref_p, deg_p, silent, nominal_frames, m);
  std::vector<double> ref_audible(static_cast<size_t>(frames));
  for (long f = 0; f < frames; ++f) ref_audible[f] = audible_power(ref_p.frame(f), m, 1.0);
  compensate_gain(ref_p, deg_p, 0, frames, m);

  std::vector<Disturbance> d(static_cast<size_t>(frames));
  DisturbanceModel disturbance(m);
  for (long f = 0; f < frames; ++f) d[f] = disturbance(ref_p.frame(f), deg_p.frame(f));

  clear_delay_drops(d, u, last, l);
  realign_bad_intervals(ref, deg, u, ref_p, deg_p, d, last, m, l, buf);

  // Long files weigh later frames more (up to 1.5 : 0.5 beyond 16 s of frames).
  std::vector<double> weight(static_cast<size_t>(frames), 1.0);
  if (frames > 1000) {
    const long n = (ref.span - 2 * l.lead) / half - 1;
    const double rise = std::min((static_cast<double>(n) - 1000.0) / 5500.0, 0.5);
    for (long f = 0; f < frames; ++f) weight[f] = (1.0 - rise) + rise * static_cast<double>(f) / static_cast<double>(n);
  }
  // Quiet reference frames weigh less; one frame's disturbance is limited.
  std::vector<double> sym(static_cast<size_t>(frames)), asym(static_cast<size_t>(frames));
  for (long f = 0; f < frames; ++f) {
    const double h = std::pow((ref_audible[f] + 1e5) / 1e7, 0.04);
    sym[f] = std::min(d[f].sym / h, kMaxFrameDisturbance);
    asym[f] = std::min(d[f].asym / h, kMaxFrameDisturbance);
  }
  const double d_sym = interval_norm(sym, weight, scored, 6.0, 2.0);
  const double d_asym = interval_norm(asym, weight, scored, 6.0, 2.0);
  return 4.5 - 0.1 * d_sym - 0.0309 * d_asym;
}

}  // namespace masa::metrics::pesq_internal
