// PESQ's time alignment: a speech envelope per 4 ms window, the delay of the whole file by
// envelope correlation, utterances of the reference, each utterance's delay by envelope
// correlation then by a histogram of frame-wise waveform correlation peaks, and the split of an
// utterance where its delay changes.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <tuple>
#include <utility>

#include "fft_plan.hpp"
#include "pesq_internal.hpp"

namespace masa::metrics::pesq_internal {

namespace {

constexpr long kSearchWindows = 75;       // how far beyond its speech an utterance's delay is searched
constexpr long kMaxUtterances = 50;
constexpr long kMinUtteranceWindows = 50;  // 200 ms
constexpr long kMinBurstWindows = 4;       // shorter bursts are not speech
constexpr long kJoinGapWindows = 50;       // shorter pauses do not end an utterance
constexpr long kMinSplitWindows = 200;     // shorter utterances are not split

// The speech envelope: per-window power, 0 outside speech, and its log relative to the
// speech threshold (the input of the envelope correlation).
struct Envelope {
  std::vector<double> level;
  std::vector<double> log_level;
};

// Stretches [start, end) of v > 0, found as rising and falling edges after index 0.
std::vector<std::pair<long, long>> positive_runs(const std::vector<double>& v) {
  std::vector<std::pair<long, long>> runs;
  long start = 0;
  for (long i = 1; i < static_cast<long>(v.size()); ++i) {
    if (v[i] > 0.0 && v[i - 1] <= 0.0) start = i;
    if (v[i] <= 0.0 && v[i - 1] > 0.0) runs.emplace_back(start, i);
  }
  return runs;
}

void negate(std::vector<double>& v, std::pair<long, long> run) {
  for (long i = run.first; i < run.second; ++i) v[i] = -v[i];
}

// The noise threshold: twelve rounds of "mean plus two deviations of the windows at or below
// the threshold", from the mean of all windows.
double noise_threshold(const std::vector<double>& v) {
  double sum = 0.0;
  for (double e : v) sum += e;
  double thr = sum / static_cast<double>(v.size());
  for (int round = 0; round < 12; ++round) {
    double noise = 0.0, spread = 0.0;
    long n = 0;
    for (double e : v)
      if (e <= thr) noise += e, ++n;
    if (n > 0) {
      noise /= static_cast<double>(n);
      for (double e : v)
        if (e <= thr) spread += (e - noise) * (e - noise);
      spread = std::sqrt(spread / static_cast<double>(n));
    }
    thr = 1.001 * (noise + 2.0 * spread);
  }
  return thr;
}

// Speech activity of the envelope windows: above the noise threshold, bursts of at most 4 windows
// dropped, weak bursts dropped when the signal-to-noise ratio is high, pauses of at most 50
// windows bridged, and onsets and offsets ramped over two windows.
Envelope speech_envelope(const Padded& s, const Layout& l) {
  const long nw = s.span / l.window;
  std::vector<double> v(static_cast<size_t>(nw));
  for (long w = 0; w < nw; ++w) {
    double e = 0.0;
    for (long i = 0; i < l.window; ++i) e += s.x[w * l.window + i] * s.x[w * l.window + i];
    v[w] = e / static_cast<double>(l.window);
  }
  const double peak = *std::max_element(v.begin(), v.end());
  const double floor = peak > 0.0 ? peak * 1e-4 : 1.0;  // 40 dB below the loudest window
  for (double& e : v) e = std::max(e, floor);

  double thr = noise_threshold(v);
  double speech = 0.0, noise = 0.0;
  long n_speech = 0;
  for (double e : v) {
    if (e > thr)
      speech += e, ++n_speech;
    else
      noise += e;
  }
  if (n_speech > 0)
    speech /= static_cast<double>(n_speech);
  else
    thr = -1.0;  // nothing stands out: every window counts as speech
  noise = n_speech < nw ? noise / static_cast<double>(nw - n_speech) : 1.0;

  // Non-speech windows are kept negated, so a run's level survives for the tests below.
  for (double& e : v)
    if (e <= thr) e = -e;
  v.front() = -floor;
  v.back() = -floor;

  for (const auto& run : positive_runs(v))
    if (run.second - run.first <= kMinBurstWindows) negate(v, run);
  if (speech >= 1000.0 * noise) {
    for (const auto& run : positive_runs(v)) {
      double sum = 0.0;
      for (long i = run.first; i < run.second; ++i) sum += v[i];
      if (sum < 3.0 * thr * static_cast<double>(run.second - run.first)) negate(v, run);
    }
  }
  const auto runs = positive_runs(v);
  for (size_t r = 1; r < runs.size(); ++r)
    if (runs[r].first - runs[r - 1].second <= kJoinGapWindows)
      for (long i = runs[r - 1].second; i < runs[r].first; ++i) v[i] = floor;
  if (runs.empty()) {
    for (double& e : v) e = std::fabs(e);
    v.front() = -floor;
    v.back() = -floor;
  }

  // Ramps: the two windows before an onset take 0.1 and 0.3 of its level, the two after an
  // offset 0.3 and 0.1 of the last speech window's.
  for (long i = 3; i < nw - 2; ++i) {
    if (v[i] > 0.0 && v[i - 2] <= 0.0) {
      v[i - 2] = v[i] * 0.1;
      v[i - 1] = v[i] * 0.3;
      ++i;
    }
    if (v[i] <= 0.0 && v[i - 1] > 0.0) {
      v[i] = v[i - 1] * 0.3;
      v[i + 1] = v[i - 1] * 0.1;
      i += 3;
    }
  }
  for (double& e : v) e = std::max(e, 0.0);

  if (thr <= 0.0) thr = floor;
  Envelope env{v, std::vector<double>(v.size(), 0.0)};
  for (size_t w = 0; w < v.size(); ++w)
    if (v[w] > thr) env.log_level[w] = std::log(v[w] / thr);
  return env;
}

// The lag (in windows, positive when the degraded envelope is later) that maximises the cross-
// correlation of ref[r0, r0 + nr) with deg[d0, d0 + nd); 0 without a positive maximum.
long envelope_lag(const std::vector<double>& ref, long r0, long nr, const std::vector<double>& deg, long d0, long nd) {
  if (nr <= 1 || nd <= 1) return 0;
  const long n = 2 * next_pow2(std::max(nr, nd));
  detail::RealFft& a = cached_fft(n, kEnvelopeSlot);
  detail::RealFft& b = cached_fft(n, kEnvelopeSlot + 1);
  std::fill(a.time(), a.time() + n, 0.0);
  std::fill(b.time(), b.time() + n, 0.0);
  for (long i = 0; i < nr; ++i) a.time()[i] = ref[r0 + i];
  for (long i = 0; i < nd; ++i) b.time()[i] = deg[d0 + i];
  a.forward();
  b.forward();
  for (long k = 0; k <= n / 2; ++k) a.freq()[k] = std::conj(a.freq()[k]) * b.freq()[k] / static_cast<double>(n);
  a.inverse();
  // a.time()[k] is the correlation at lag k (k < nd) or k - n (the negative lags, down to 1 - nr).
  double best = 0.0;
  long best_lag = 0;
  for (long lag = 1 - nr; lag < nd; ++lag) {
    const double c = a.time()[lag >= 0 ? lag : lag + n];
    if (c > best) best = c, best_lag = lag;
  }
  return best_lag;
}

// An envelope delay (samples) of the reference's windows [start, end), searched around base.
long envelope_delay(const Envelope& ref, const Envelope& deg, long start, long end, long base, const Layout& l) {
  const long deg_windows = static_cast<long>(deg.log_level.size());
  long r0 = start;
  long d0 = r0 + base / l.window;
  if (d0 < 0) {
    r0 = -base / l.window;
    d0 = 0;
  }
  const long nr = end - r0;
  const long nd = std::min(nr, deg_windows - d0);
  return envelope_lag(ref.log_level, r0, nr, deg.log_level, d0, nd) * l.window + base;
}

// |cross-correlation| of Hann-windowed frames of the reference and the degraded signal,
// circular over the frame: entry k is the degraded frame later by k (or k - n) samples.
class FrameCorrelator {
 public:
  explicit FrameCorrelator(long n)
      : n_(n), ref_(cached_fft(n, kFrameSlot)), deg_(cached_fft(n, kFrameSlot + 1)), window_(static_cast<size_t>(n)) {
    for (long i = 0; i < n; ++i) window_[i] = 0.5 * (1.0 - std::cos(2.0 * M_PI * static_cast<double>(i) / n));
  }
  long size() const { return n_; }
  const double* operator()(const double* ref, const double* deg) {
    for (long i = 0; i < n_; ++i) {
      ref_.time()[i] = ref[i] * window_[i];
      deg_.time()[i] = deg[i] * window_[i];
    }
    ref_.forward();
    deg_.forward();
    for (long k = 0; k <= n_ / 2; ++k)
      ref_.freq()[k] = std::conj(ref_.freq()[k]) * deg_.freq()[k] / static_cast<double>(n_);
    ref_.inverse();
    for (long i = 0; i < n_; ++i) ref_.time()[i] = std::fabs(ref_.time()[i]);
    return ref_.time();
  }

 private:
  long n_;
  detail::RealFft &ref_, &deg_;
  std::vector<double> window_;
};

// The histogram of frame-wise correlation peaks: each frame adds weight (its peak)^(1/8) at every
// lag within 1% of its peak, spread over a triangle of +-n/64 lags.
class DelayHistogram {
 public:
  explicit DelayHistogram(long n) : h_(static_cast<size_t>(n), 0.0), half_width_(n / 64) {}

  void add(const double* corr) {
    const long n = static_cast<long>(h_.size());
    const double level = 0.99 * *std::max_element(corr, corr + n);
    const double weight = std::pow(level, 0.125);
    for (long k = 0; k < n; ++k) {
      if (corr[k] <= level) continue;
      total_ += weight;
      for (long j = 1 - half_width_; j < half_width_; ++j)
        h_[(k + j + n) % n] += weight * static_cast<double>(half_width_ - std::labs(j)) / static_cast<double>(half_width_);
    }
  }

  // The most frequent lag (samples, within +-n/2) and its share of the total weight.
  std::pair<long, double> peak() const {
    const long n = static_cast<long>(h_.size());
    double best = 0.0;
    long lag = 0;
    for (long k = 0; k < n; ++k)
      if (h_[k] > best) best = h_[k], lag = k;
    if (lag >= n / 2) lag -= n;
    return {lag, total_ > 0.0 ? best / total_ : 0.0};
  }

 private:
  std::vector<double> h_;
  long half_width_;
  double total_ = 0.0;
};

struct Signals {
  const Padded& ref;
  const Padded& deg;
  const Envelope& ref_env;
  const Envelope& deg_env;
  const Layout& layout;
};

// Frames stepping forward by a quarter frame from reference sample `from` (shifted when the
// degraded start would be negative) at the given delay; adds those that end by `limit` to h.
class ForwardFrames {
 public:
  ForwardFrames(const Signals& s, long from, long delay, FrameCorrelator& corr)
      : s_(s), corr_(corr), hist_(corr.size()), r_(from), d_(from + delay) {
    if (d_ < 0) {
      r_ = -delay;
      d_ = 0;
    }
  }
  std::pair<long, double> until(long limit) {
    const long n = corr_.size();
    while (d_ + n <= s_.deg.span && r_ + n <= limit && r_ + n <= static_cast<long>(s_.ref.x.size())) {
      hist_.add(corr_(s_.ref.x.data() + r_, s_.deg.x.data() + d_));
      r_ += n / 4;
      d_ += n / 4;
    }
    return hist_.peak();
  }

 private:
  const Signals& s_;
  FrameCorrelator& corr_;
  DelayHistogram hist_;
  long r_, d_;
};

// The same stepping backward from the frame that ends at reference sample `to`.
class BackwardFrames {
 public:
  BackwardFrames(const Signals& s, long to, long delay, FrameCorrelator& corr)
      : s_(s), corr_(corr), hist_(corr.size()), r_(to - corr.size()), d_(r_ + delay) {
    if (d_ + corr.size() > s.deg.span) {
      d_ = s.deg.span - corr.size();
      r_ = d_ - delay;
    }
  }
  std::pair<long, double> until(long limit) {
    const long n = corr_.size();
    while (d_ >= 0 && r_ >= limit && r_ + n <= static_cast<long>(s_.ref.x.size())) {
      hist_.add(corr_(s_.ref.x.data() + r_, s_.deg.x.data() + d_));
      r_ -= n / 4;
      d_ -= n / 4;
    }
    return hist_.peak();
  }

 private:
  const Signals& s_;
  FrameCorrelator& corr_;
  DelayHistogram hist_;
  long r_, d_;
};

// Utterances: runs of reference speech of at least 50 windows whose degraded counterpart (by the
// whole-file delay) lies inside the degraded signal, with their search windows.
std::vector<Utterance> find_utterances(const Signals& s, long crude) {
  const Layout& l = s.layout;
  const auto& v = s.ref_env.level;
  const long nw = static_cast<long>(v.size());
  const long deg_first = kMinUtteranceWindows - crude / l.window;
  const long deg_last = (s.deg.span - crude) / l.window - kMinUtteranceWindows;
  std::vector<Utterance> out;
  bool in_speech = false;
  long start = 0;
  for (long w = 0; w < nw && static_cast<long>(out.size()) < kMaxUtterances; ++w) {
    if (v[w] > 0.0 && !in_speech) {
      in_speech = true;
      start = w;
    }
    if ((v[w] == 0.0 || w == nw - 1) && in_speech) {
      in_speech = false;
      if (w - start >= kMinUtteranceWindows && start < deg_last && w > deg_first) {
        Utterance u;
        u.search_start = std::max(start - kSearchWindows, 0L);
        u.search_end = std::min(w + kSearchWindows, nw - 1);
        u.start = start;
        u.end = w;
        out.push_back(u);
      }
    }
  }
  return out;
}

// The fine delay of an utterance over its search windows, around its envelope delay.
void fine_align(const Signals& s, Utterance& u, FrameCorrelator& corr) {
  const long w = s.layout.window;
  ForwardFrames frames(s, u.search_start * w, u.delay_estimate, corr);
  const auto [lag, confidence] = frames.until(u.search_end * w);
  u.delay = u.delay_estimate + lag;
  u.confidence = confidence;
}

// Utterance boundaries: each pause is shared at its middle; the first starts and the last ends
// 75 windows inside the padding; then boundaries are moved so that no utterance reads outside
// the degraded signal and neighbours do not overlap in the degraded signal.
void set_boundaries(const Signals& s, std::vector<Utterance>& u) {
  const long w = s.layout.window;
  const long nw = static_cast<long>(s.ref_env.level.size());
  const size_t n = u.size();
  u.front().start = kSearchWindows;
  u.back().end = nw - kSearchWindows;
  for (size_t i = 1; i < n; ++i) {
    const long mid = (u[i].start + u[i - 1].end) / 2;
    u[i].start = mid;
    u[i - 1].end = mid;
  }
  if (u.front().start * w + u.front().delay < kSearchWindows * w)
    u.front().start = kSearchWindows + (w - 1 - u.front().delay) / w;
  if (u.back().end * w + u.back().delay > s.deg.span - kSearchWindows * w)
    u.back().end = (s.deg.span - u.back().delay) / w - kSearchWindows;
  for (size_t i = 1; i < n; ++i) {
    const long this_start = u[i].start * w + u[i].delay;
    const long last_end = u[i - 1].end * w + u[i - 1].delay;
    if (this_start < last_end) {
      const long mid = (this_start + last_end) / 2;
      u[i].start = (w - 1 + mid - u[i].delay) / w;
      u[i - 1].end = (mid - u[i - 1].delay) / w;
    }
  }
}

// A split of an utterance into two parts with different delays.
struct Split {
  long at = 0;  // window
  long estimate1 = 0, delay1 = 0;
  double confidence1 = 0.0;
  long estimate2 = 0, delay2 = 0;
  double confidence2 = 0.0;
};

// Tries break points through the utterance's speech; at each, both parts are aligned on their
// own (envelope, then histogram). The best break point is the one whose parts differ in delay by
// at least a window and are both more confidently aligned than the whole.
std::optional<Split> best_split(const Signals& s, const Utterance& u, long speech_start, long speech_end,
                                FrameCorrelator& corr) {
  const Layout& l = s.layout;
  const long len = speech_end - speech_start;
  const long delta = l.align_fft / (4 * l.window);  // a quarter frame, in windows
  const long step = static_cast<long>((0.801 * static_cast<double>(len) + 40.0 * delta - 1.0) / (40.0 * delta)) * delta;
  const long margin = std::max(len / 10, kSearchWindows);

  std::vector<long> points{speech_start + margin};
  while (static_cast<long>(points.size()) < 40) {
    const long next = points.back() + step;
    if (next > speech_end - margin) break;
    points.push_back(next);
  }
  const size_t np = points.size();

  std::vector<Split> cand(np);
  for (size_t i = 0; i < np; ++i) {
    cand[i].at = points[i];
    cand[i].estimate1 = envelope_delay(s.ref_env, s.deg_env, u.start, points[i], u.delay_estimate, l);
    cand[i].estimate2 = envelope_delay(s.ref_env, s.deg_env, points[i], u.end, u.delay_estimate, l);
  }
  // The first parts all start at the utterance's start, so for one estimate the histogram of a
  // later break point continues the earlier one's.
  std::map<long, ForwardFrames> forward;
  for (size_t i = 0; i < np; ++i) {
    auto it = forward.try_emplace(cand[i].estimate1, s, u.start * l.window, cand[i].estimate1, corr).first;
    std::tie(cand[i].delay1, cand[i].confidence1) = it->second.until(points[i] * l.window);
    cand[i].delay1 += cand[i].estimate1;
  }
  std::map<long, BackwardFrames> backward;
  for (size_t i = np; i-- > 0;) {
    if (cand[i].confidence1 <= u.confidence) continue;
    auto it = backward.try_emplace(cand[i].estimate2, s, u.end * l.window, cand[i].estimate2, corr).first;
    std::tie(cand[i].delay2, cand[i].confidence2) = it->second.until(points[i] * l.window);
    cand[i].delay2 += cand[i].estimate2;
  }

  std::optional<Split> best;
  double best_sum = 0.0;
  for (const Split& c : cand) {
    if (c.confidence1 <= u.confidence || c.confidence2 <= u.confidence) continue;
    if (std::labs(c.delay2 - c.delay1) < l.window) continue;
    if (c.confidence1 + c.confidence2 <= best_sum) continue;
    best = c;
    best_sum = c.confidence1 + c.confidence2;
  }
  return best;
}

// Splits utterances at delay changes until none is found or the utterance count is reached; a
// split's first part is tried again.
void split_utterances(const Signals& s, std::vector<Utterance>& utts, FrameCorrelator& corr) {
  const Layout& l = s.layout;
  const long w = l.window;
  const auto& v = s.ref_env.level;
  const long last_window = static_cast<long>(v.size()) - 1;
  size_t id = 0;
  while (id < utts.size() && static_cast<long>(utts.size()) < kMaxUtterances) {
    const Utterance u = utts[id];
    long speech_start = u.start;
    while (speech_start < u.end && v[speech_start] <= 0.0) ++speech_start;
    long speech_end = std::min(u.end, last_window);
    while (speech_end > u.start && v[speech_end] <= 0.0) --speech_end;
    ++speech_end;
    if (speech_end - speech_start < kMinSplitWindows) {
      ++id;
      continue;
    }
    const auto split = best_split(s, u, speech_start, speech_end, corr);
    if (!split) {
      ++id;
      continue;
    }
    Utterance first = u, second = u;
    first.delay_estimate = split->estimate1;
    first.delay = split->delay1;
    first.confidence = split->confidence1;
    second.delay_estimate = split->estimate2;
    second.delay = split->delay2;
    second.confidence = split->confidence2;
    if (split->delay2 < split->delay1) {
      first.end = split->at;
      second.start = split->at;
    } else {
      // A delay increase repeats degraded samples: let the parts overlap by half the jump each.
      const long half = (split->delay2 - split->delay1) / (2 * w);
      first.end = split->at + half;
      second.start = split->at - half;
    }
    if ((first.start - kSearchWindows) * w + split->delay1 < 0)
      first.start = kSearchWindows + (w - 1 - split->delay1) / w;
    if (second.end * w + split->delay2 > s.deg.span - kSearchWindows * w)
      second.end = (s.deg.span - split->delay2) / w - kSearchWindows;
    utts[id] = first;
    utts.insert(utts.begin() + static_cast<long>(id) + 1, second);
  }
}

}  // namespace

std::vector<Utterance> align_utterances(const Padded& ref, const Padded& deg, const Layout& l) {
  const Envelope ref_env = speech_envelope(ref, l);
  const Envelope deg_env = speech_envelope(deg, l);
  const Signals s{ref, deg, ref_env, deg_env, l};
  const long crude = envelope_lag(ref_env.log_level, 0, ref.span / l.window, deg_env.log_level, 0,
                                  deg.span / l.window) *
                     l.window;
  std::vector<Utterance> utts = find_utterances(s, crude);
  if (utts.empty()) return utts;
  FrameCorrelator corr(l.align_fft);
  for (Utterance& u : utts) {
    u.delay_estimate = envelope_delay(ref_env, deg_env, u.search_start, u.search_end, crude, l);
    fine_align(s, u, corr);
  }
  set_boundaries(s, utts);
  split_utterances(s, utts, corr);
  return utts;
}

}  // namespace masa::metrics::pesq_internal
