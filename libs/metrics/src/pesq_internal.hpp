#pragma once
// PESQ's stages and the signal layout they share (private to libs/metrics).
#include <span>
#include <vector>

#include "fft_plan.hpp"
#include "masa/metrics/pesq.hpp"
#include "masa/metrics/pesq_stages.hpp"

namespace masa::metrics::pesq_internal {

// The sizes the standard derives from the rate.
struct Layout {
  int rate = 0;
  long window = 0;     // envelope (VAD) window: 4 ms
  long lead = 0;       // zeros before and after the samples: 75 windows (the search buffer)
  long tail = 0;       // zeros after the trailing lead: 320 ms
  long align_fft = 0;  // fine-alignment frame: 64 ms
  long frame = 0;      // perceptual-model frame: 32 ms, hop frame / 2
};
Layout layout_for(int rate);

// A signal in the standard's layout: lead zeros, the samples, lead zeros, then tail zeros.
// Every stage indexes into this one buffer, so the stages' offsets are the standard's.
struct Padded {
  std::vector<double> x;  // span + tail values
  long span = 0;          // lead + samples + lead
};

// --- Bark bands (pesq_bark.cpp) ------------------------------------------------------------
// The band table with the per-band constants of the loudness law, and allocation-free mappings.
struct BandModel {
  std::vector<int> bins;
  std::vector<double> correction;
  std::vector<double> exponent;   // Zwicker exponent of the band
  std::vector<double> prefactor;  // Sl * (threshold / 0.5)^exponent
  pesq_stages::BarkTable table;   // views into the above and the constant tables
  size_t bands() const { return bins.size(); }
  void power(const double* bin_power, double* out) const;  // frame/2 bin powers -> band powers
  void loudness(const double* power, double* out) const;   // band powers -> loudness densities
};
const BandModel& band_model(int rate);  // throws MetricError unless 8000 or 16000

// --- filters (pesq_filters.cpp) ---------------------------------------------------------------
// Scales the signal so that its power in the 350-3250 Hz band, averaged over the longer signal's
// length (longest_span), is the standard's 1e7. Leaves a signal without power there unscaled.
// Returns the power before scaling.
double align_level(Padded& s, long longest_span, const Layout& layout);
// The listening path of the mode: the IRS receive characteristic (narrowband), or P.862.2's
// high-pass with its edges faded in and out (wideband).
void apply_input_filter(Padded& s, PesqMode mode, const Layout& layout);
// The copy the time alignment works on (into `out`, without the tail): mean removed, edges faded,
// and the standard's alignment pre-filter (IIR) applied.
void alignment_copy(const Padded& s, Padded& out, const Layout& layout);

// --- time alignment (pesq_alignment.cpp) -----------------------------------------------------
// One utterance of the reference, in envelope windows of the padded layout, and its delay.
struct Utterance {
  long search_start = 0, search_end = 0;  // where its delay is searched
  long start = 0, end = 0;                // the reference frames it governs
  long delay_estimate = 0;                // envelope-based delay (samples)
  long delay = 0;                         // fine delay (samples)
  double confidence = 0.0;
};
// The utterances of the reference with their delays; empty when the reference has no speech.
std::vector<Utterance> align_utterances(const Padded& ref_filtered, const Padded& deg_filtered, const Layout& layout);

// --- perceptual model (pesq_perceptual.cpp) --------------------------------------------------
// The model's large buffers, kept by the caller (see Workspace).
struct ModelBuffers {
  std::vector<double> ref_power, deg_power;  // Bark power per frame
  std::vector<double> aligned, realigned;    // the degraded signal at the utterances' delays, then re-aligned
};
// The raw score of the level-aligned, input-filtered signals (equal spans) under the alignment.
double perceptual_score(const Padded& ref, const Padded& deg, const std::vector<Utterance>& utterances,
                        const Layout& layout, ModelBuffers& buffers);

// The buffers of one call, kept by each thread for its next call: a call needs megabytes, and on
// fresh memory the page faults cost about as much as the computation.
struct Workspace {
  Padded ref, deg;              // level-aligned and input-filtered
  Padded ref_align, deg_align;  // the alignment's copies
  ModelBuffers model;
};
Workspace& thread_workspace();

// --- shared helpers ------------------------------------------------------------------------------
long next_pow2(long n);
// Runs a cascade of biquads [b0 b1 b2 a1 a2] (a0 = 1) over x in place, from zero state (1, 8 or 12
// sections).
void biquad_cascade(std::span<const double> sections, std::span<double> x);
// This thread's FFT of size n, kept between calls: planning (even FFTW_ESTIMATE) costs more than
// the transforms at the file-long sizes. `slot` tells apart transforms of one size used together;
// the curve filter's slot is in place (see RealFft).
detail::RealFft& cached_fft(long n, int slot);
// The slots of the stages (each stage's transforms are its own, whatever their sizes).
constexpr int kCurveSlot = 0, kEnvelopeSlot = 1, kFrameSlot = 3, kAnalyserSlot = 5, kMagnitudeSlot = 6;

}  // namespace masa::metrics::pesq_internal
