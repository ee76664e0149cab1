#pragma once
// FFT convolution (FFTW, single precision, overlap-add) of one input with several responses,
// static or changing over time.
#include <complex>
#include <cstddef>
#include <functional>
#include <span>
#include <vector>

namespace masa::sim {

// y_m = x * h_m for every response h_m, each out_length samples long (the full convolution is
// x.size() + h.size() - 1 long; longer outputs are zero-padded, shorter ones truncated).
std::vector<std::vector<float>> convolve(std::span<const float> x, const std::vector<std::vector<float>>& responses,
                                         size_t out_length);

// Time-varying convolution by block cross-fade: the input is cut into blocks of 2 * hop
// samples centred on b * hop and weighted by sin^2 windows that sum to one; block b is
// convolved with responses_at(b) (the responses for the source position at time b * hop,
// all of one length, one per output) and the results are overlap-added. Blocks whose input
// is all zero are skipped without asking for their responses.
using BlockResponses = std::function<std::vector<std::vector<float>>(size_t block)>;
std::vector<std::vector<float>> convolve_time_varying(std::span<const float> x, size_t hop, size_t outputs,
                                                      size_t response_length, const BlockResponses& responses_at,
                                                      size_t out_length);

// Adds the part of y beyond `period` back onto its start, modulo period (circular
// convolution: the steady state of a signal repeated forever), and truncates y to period.
void wrap_to_period(std::vector<float>& y, size_t period);

}  // namespace masa::sim
