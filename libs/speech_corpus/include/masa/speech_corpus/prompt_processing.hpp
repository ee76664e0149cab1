#pragma once
// How one decoded prompt becomes corpus material: trim the silence around it, scale it to the
// corpus' active speech level, and find where in it speech is active.
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace masa::speech {

// Part of every cache's identity: bump it when process_prompt() changes.
inline constexpr uint32_t kPromptProcessingVersion = 1;

// Active speech level in dB re full-scale RMS, after ITU-T P.56's idea: the mean power over
// 10 ms frames louder than (level - 15.9 dB), solved by fixed-point iteration. Returns -inf for
// silence.
double active_level_db(std::span<const float> x, int sample_rate);

struct ProcessedPrompt {
  std::vector<float> samples;                           // empty when the input holds no speech
  std::vector<std::pair<uint64_t, uint64_t>> segments;  // active [a, b) sample ranges
  double gain_db = 0.0;                                 // scaling applied
};

// Trims leading/trailing silence (frames 40 dB below the loudest, keeping 30 ms before and
// 100 ms after for onsets and decays, with short raised-cosine fades), scales to
// kActiveLevelDb (lowered where the peak would pass 0.95) and marks active speech (frames
// above the P.56 threshold; gaps under 0.25 s bridged).
ProcessedPrompt process_prompt(std::span<const float> x, int sample_rate);

}  // namespace masa::speech
