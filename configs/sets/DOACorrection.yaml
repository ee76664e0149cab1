# The full system: FrequencySelection + onlinesqa and the quality-driven DOA optimizer.
name: DOACorrection
description: speech quality corrects the direction the beamformer is steered at
array: aira3
agents:
  - name: soundloc
    params: {max_sources: 3}
  - name: freqselect
    params: {time_between_predictions: 0.5}
  - name: doaoptimizer
    params: {eta: 0.3, wait_for_qual: 1.5, merge_doas: true, quality_type: stoi, opt_correction: true, waiting_doa: 15.0}
  - name: beamformphase
    params: {min_phase: 20.0, mag_mult: 0.1, mag_threshold: 0.0001, initial_doa: 15.0}
  - name: lstmmask
  - name: onlinesqa
    params: {hop: 1.5, window: 3.0, stoi_alpha: 0.1, min_speech_share: 0.75}
audio:
  - {from: input, to: soundloc.mics}
  - {from: "input[0]", to: freqselect.mic}
  - {from: input, to: beamformphase.mics}
topics:
  /theta_est: {latency: 0.0, depth: 1000}
  /theta: {latency: 0.0, depth: 1000}
  /doafrequencies: {latency: 0.0, depth: 1000}
  /jackaudio: {latency: 0.0, depth: 1000}
  /jackaudio_filtered: {latency: 0.0, depth: 1000}
  /STOI: {latency: 0.0, depth: 1000}
