#pragma once
// PESQ through an external backend, as a cross-check of the in-house implementation
// (libs/metrics pesq.hpp): Python's `pesq` module (pip package "pesq") or a `pesq` command (the
// ITU reference program: pesq +RATE [+wb] REF DEG), when one is installed.
//
// `backend` selects it: "auto" (python module, then command), "python" or "command"
// (MASA_PESQ_CROSS_CHECK carries it). MASA_PESQ_PYTHON names the interpreter (default python3).
#include <string>
#include <vector>

namespace masa::evaluation {

struct PesqOutcome {
  bool available = false;
  double mos_lqo = 0.0;  // P.862.2 (wb, 16 kHz) or P.862.1 (nb, 8 kHz) MOS-LQO
  std::string mode;      // "wb" or "nb"
  std::string backend;   // "python:pesq" or the command's path
  std::string reason;    // why it is unavailable
};

// ref and deg: mono, same length, at `rate` (8000 → nb, 16000 → wb; other rates are resampled
// to 16 kHz here).
// PESQ's rates: 8 and 16 kHz as they are, any other rate resampled to 16 kHz (both signals);
// returns the rate the signals are at afterwards.
int to_pesq_rate(std::vector<float>& ref, std::vector<float>& deg, int rate);

PesqOutcome pesq_external(const std::vector<float>& ref, const std::vector<float>& deg, int rate, const std::string& backend);

}  // namespace masa::evaluation
