# The paper's Linear set: soundloc → dummy optimizer (most confident DOA every 1.5 s) →
# phase beamformer → enhancer (lstmmask: docs/results/models.md says why not demucs). Reference values: docs/design.md §12.1.
name: Linear
description: localize, steer, enhance — no feedback
array: aira3
agents:
  - name: soundloc
    params: {max_sources: 3}
  - name: doaoptimizer_dummy
    params: {wait_for_qual: 1.5}
  - name: beamformphase
    params: {min_phase: 20.0, mag_mult: 0.1, mag_threshold: 0.0001, initial_doa: 15.0}
  - name: lstmmask
audio:
  - {from: input, to: soundloc.mics}
  - {from: input, to: beamformphase.mics}
topics:
  /theta_est: {latency: 0.0, depth: 1000}
  /theta: {latency: 0.0, depth: 1000}
  /jackaudio: {latency: 0.0, depth: 1000}
  /jackaudio_filtered: {latency: 0.0, depth: 1000}
