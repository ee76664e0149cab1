# The beamformer steered at a fixed direction (initial_doa; nothing publishes /theta), demucs and
# onlinesqa: no localization, no feedback. For the paper's onlinesqa sweeps (t_i at 15°, t_w at
# the true DOA; scripts/sweeps/onlinesqa_sweeps.sh, docs/results/onlinesqa.md).
name: FixedSteering
description: beamformer fixed at initial_doa, demucs, onlinesqa — no localization, no feedback
array: aira3
agents:
  - name: beamformphase
    params: {min_phase: 20.0, mag_mult: 0.1, mag_threshold: 0.0001, initial_doa: 0.0}
  - name: demucs
    params: {input_length: 0.512}
  - name: onlinesqa
    params: {hop: 1.5, window: 3.0, stoi_alpha: 0.1, min_speech_share: 0.75}
audio:
  - {from: input, to: beamformphase.mics}
topics:
  /jackaudio: {latency: 0.0, depth: 1000}
  /jackaudio_filtered: {latency: 0.0, depth: 1000}
