# Linear + freqselect: the urban-sound class of the reference mic tells soundloc which
# frequencies to ignore.
name: FrequencySelection
description: Linear plus the frequency-selection feedback to soundloc
array: aira3
agents:
  - name: soundloc
    params: {max_sources: 3}
  - name: freqselect
    params: {time_between_predictions: 0.5}
  - name: doaoptimizer_dummy
    params: {wait_for_qual: 1.5}
  - name: beamformphase
    params: {min_phase: 20.0, mag_mult: 0.1, mag_threshold: 0.0001, initial_doa: 15.0}
  - name: lstmmask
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
