// PESQ's entry points: input checks, the signal layout, the order of the stages, the mappings.
#include "masa/metrics/pesq.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "pesq_internal.hpp"

namespace masa::metrics {

namespace pi = pesq_internal;

namespace pesq_internal {

Workspace& thread_workspace() {
  thread_local Workspace ws;
  return ws;
}

Layout layout_for(int rate) {
  Layout l;
  l.rate = rate;
  l.window = rate / 250;     // 4 ms
  l.lead = 75 * l.window;    // 300 ms
  l.tail = 320 * rate / 1000;
  l.align_fft = rate / 1000 * 64;
  l.frame = 8 * l.window;    // 32 ms
  return l;
}

}  // namespace pesq_internal

namespace {

std::string rate_text(int rate) { return std::to_string(rate) + " Hz"; }

void check_rates(int ref_rate, int deg_rate, PesqMode mode) {
  if (ref_rate != deg_rate)
    throw MetricError("pesq: the reference is at " + rate_text(ref_rate) + " but the degraded signal at " +
                      rate_text(deg_rate) + " (the rates must match)");
  if (ref_rate != 8000 && ref_rate != 16000)
    throw MetricError("pesq: unsupported sample rate " + rate_text(ref_rate) + " (8000 or 16000 Hz)");
  if (mode == PesqMode::wideband && ref_rate != 16000)
    throw MetricError("pesq: wideband mode (P.862.2) needs 16000 Hz, got " + rate_text(ref_rate));
}

// The signal in the standard's layout (into p), after checking its length and values.
template <typename T>
void checked_pad(std::span<const T> x, int rate, const char* what, pi::Padded& p) {
  if (static_cast<long>(x.size()) < rate / 4)
    throw MetricError(std::string("pesq: the ") + what + " is shorter than 0.25 s (" + std::to_string(x.size()) +
                      " samples at " + rate_text(rate) + ", at least " + std::to_string(rate / 4) + " needed)");
  const pi::Layout l = pi::layout_for(rate);
  p.span = static_cast<long>(x.size()) + 2 * l.lead;
  p.x.assign(static_cast<size_t>(p.span + l.tail), 0.0);
  for (size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]))
      throw MetricError(std::string("pesq: the ") + what + " has a non-finite sample at index " + std::to_string(i));
    p.x[static_cast<size_t>(l.lead) + i] = static_cast<double>(x[i]);
  }
}

// Levels both signals (in ws.ref and ws.deg), filters them for the listening path, and aligns
// them in time.
std::vector<pi::Utterance> prepare(pi::Workspace& ws, const pi::Layout& l, PesqMode mode) {
  const long longest = std::max(ws.ref.span, ws.deg.span);
  if (pi::align_level(ws.ref, longest, l) <= 0.0)
    throw MetricError("pesq: the reference is silent (no power in the 350-3250 Hz speech band)");
  if (pi::align_level(ws.deg, longest, l) <= 0.0)
    throw MetricError("pesq: the degraded signal is silent (no power in the 350-3250 Hz speech band)");
  pi::apply_input_filter(ws.ref, mode, l);
  pi::apply_input_filter(ws.deg, mode, l);
  pi::alignment_copy(ws.ref, ws.ref_align, l);
  pi::alignment_copy(ws.deg, ws.deg_align, l);
  auto utterances = pi::align_utterances(ws.ref_align, ws.deg_align, l);
  if (utterances.empty()) throw MetricError("pesq: no speech found in the reference (no utterance detected)");
  return utterances;
}

template <typename T>
std::vector<pi::Utterance> checked_prepare(std::span<const T> ref, std::span<const T> deg, int rate, PesqMode mode,
                                           pi::Workspace& ws) {
  checked_pad(ref, rate, "reference", ws.ref);
  checked_pad(deg, rate, "degraded signal", ws.deg);
  return prepare(ws, pi::layout_for(rate), mode);
}

template <typename T>
PesqResult run(std::span<const T> ref, int ref_rate, std::span<const T> deg, int deg_rate, PesqMode mode) {
  check_rates(ref_rate, deg_rate, mode);
  pi::Workspace& ws = pi::thread_workspace();
  const pi::Layout l = pi::layout_for(ref_rate);
  const auto utterances = checked_prepare(ref, deg, ref_rate, mode, ws);
  // The model reads both signals over the longer one's length, the shorter padded with zeros.
  const long longest = std::max(ws.ref.span, ws.deg.span);
  for (pi::Padded* s : {&ws.ref, &ws.deg}) {
    s->span = longest;
    s->x.resize(static_cast<size_t>(longest + l.tail), 0.0);
  }
  PesqResult r;
  r.raw = pi::perceptual_score(ws.ref, ws.deg, utterances, l, ws.model);
  r.mos_lqo = mode == PesqMode::narrowband ? pesq_nb_mos_lqo(r.raw) : pesq_wb_mos_lqo(r.raw);
  return r;
}

}  // namespace

double pesq_nb_mos_lqo(double raw) { return 0.999 + 4.0 / (1.0 + std::exp(-1.4945 * raw + 4.6607)); }
double pesq_wb_mos_lqo(double raw) { return 0.999 + 4.0 / (1.0 + std::exp(-1.3669 * raw + 3.8224)); }

PesqResult pesq(std::span<const float> ref, int ref_rate, std::span<const float> deg, int deg_rate, PesqMode mode) {
  return run(ref, ref_rate, deg, deg_rate, mode);
}
PesqResult pesq(std::span<const float> ref, std::span<const float> deg, int rate, PesqMode mode) {
  return run(ref, rate, deg, rate, mode);
}
PesqResult pesq(std::span<const double> ref, std::span<const double> deg, int rate, PesqMode mode) {
  return run(ref, rate, deg, rate, mode);
}

namespace pesq_stages {

std::vector<AlignedUtterance> align(std::span<const float> ref, std::span<const float> deg, int rate, PesqMode mode) {
  check_rates(rate, rate, mode);
  const pi::Layout l = pi::layout_for(rate);
  std::vector<AlignedUtterance> out;
  for (const pi::Utterance& u : checked_prepare(ref, deg, rate, mode, pi::thread_workspace())) {
    // Windows of the padded layout to seconds from the first sample.
    auto seconds = [&](long window) { return static_cast<double>(window * l.window - l.lead) / rate; };
    out.push_back({seconds(u.start), seconds(u.end), u.delay, u.confidence});
  }
  return out;
}

}  // namespace pesq_stages

}  // namespace masa::metrics
