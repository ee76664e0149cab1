#pragma once
// PESQ: ITU-T P.862 (narrowband), its P.862.1 MOS-LQO mapping and the P.862.2 wideband
// extension. Written from the published algorithm: level alignment to a fixed power, the input
// filter of the mode (IRS receive characteristic, or P.862.2's 100 Hz high-pass), time alignment
// (envelope correlation over the whole file, utterances, per-utterance envelope and histogram
// alignment, utterance splitting at delay changes), the perceptual model (Bark power, frequency
// and gain compensation, Zwicker loudness, symmetric and asymmetric disturbance with a deadzone,
// realignment of bad intervals, Lp aggregation over split-second intervals and the file).
#include <span>

#include "masa/metrics/stoi.hpp"  // MetricError

namespace masa::metrics {

enum class PesqMode {
  narrowband,  // P.862 + P.862.1, at 8 or 16 kHz
  wideband,    // P.862.2, at 16 kHz only
};

struct PesqResult {
  // The raw P.862 score, 4.5 - 0.1 d_sym - 0.0309 d_asym (about -0.5 .. 4.5). In wideband mode it is
  // the same score computed with P.862.2's input filter, which the standard does not report.
  double raw = 0.0;
  double mos_lqo = 0.0;  // P.862.1 (narrowband) or P.862.2 (wideband) mapping of raw
};

// ref and deg are the reference and degraded signals at the same rate (8000 or 16000 Hz; wideband
// needs 16000). They may differ in length: the shorter is padded with zeros, as the standard
// does. The input's overall gain does not matter (each signal is scaled to the standard's level).
// Throws MetricError for an unsupported or mismatched rate, wideband at 8 kHz, a signal shorter
// than 0.25 s, non-finite samples, a reference without speech, or a signal without any power in
// the 350-3250 Hz band the level is measured in (the standard cannot scale it).
// Each thread keeps its buffers and FFT plans for its next call (about 10 MB after 10 s at
// 16 kHz): fresh memory and plans cost as much as the computation.
PesqResult pesq(std::span<const float> ref, std::span<const float> deg, int rate, PesqMode mode);
PesqResult pesq(std::span<const float> ref, int ref_rate, std::span<const float> deg, int deg_rate, PesqMode mode);
PesqResult pesq(std::span<const double> ref, std::span<const double> deg, int rate, PesqMode mode);

// The raw-score mappings to MOS-LQO (1.02 .. 4.55 and 1.04 .. 4.64 over the raw range).
double pesq_nb_mos_lqo(double raw);  // P.862.1
double pesq_wb_mos_lqo(double raw);  // P.862.2

}  // namespace masa::metrics
