#pragma once
// Scores a trained QE-S file with the project's engine (what onlinesqa runs): correlation with
// the intrusive labels on held-out scenes, and the steering sweep MASA relies on — the estimate
// over steering offsets around the true DOA of a rendered scene must peak at the target.
#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "quality_dataset.hpp"

namespace masa::training {

// Correlations overall, per kind, and over the beam-derived windows (steering errors 0–30°).
nlohmann::json evaluate_quality(const std::filesystem::path& model, const std::vector<QualityWindow>& set);

struct QualitySweepOptions {
  std::filesystem::path scene_dir;  // written by `masa sim` (mixture.wav, truth.json, refs/)
  std::filesystem::path model;      // qe-s
  std::filesystem::path enhancer;   // demucs (empty = score the beamformer output itself)
  std::vector<double> offsets_deg;  // steering minus the target's true DOA
  beamforming::Method method = beamforming::Method::PhaseMask;
  int window = 48128, hop = 24000;
  double min_speech = 0.75;
};

// Per offset: the mean estimated and true STOI / SI-SDR over the speech windows; the offsets
// where each estimate peaks.
nlohmann::json sweep_quality(const QualitySweepOptions& o);

}  // namespace masa::training
