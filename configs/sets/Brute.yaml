# The reference's Brute paradigm: instead of following a quality gradient, doaoptimizer_brute asks
# onlinesqa_brute every 0.25 s for the estimated quality of 5 steerings over θ ± 15° of the same
# 3-s window and moves to the best, merged with soundloc's estimate. MVDR beamforming as in the
# reference; our lstmmask enhancer in place of its muse (not available).
name: Brute
description: brute-force steering search by estimated quality (MVDR + lstmmask)
array: aira3
agents:
  - name: soundloc
    params: {max_sources: 3}
  - name: freqselect
    params: {time_between_predictions: 0.5}
  - name: doaoptimizer_brute
    params: {wait_for_qual: 0.25, range_initial: 15.0, range_final: 15.0, steps: 5, max_iterations: 50, merge_doas: true,
             quality_type: stoi, waiting_doa: 15.0}
  - name: beamformmvdr
    params: {initial_doa: 15.0}
  - name: lstmmask
  - name: onlinesqa_brute
    params: {window: 3.0, method: mvdr}
audio:
  - {from: input, to: soundloc.mics}
  - {from: "input[0]", to: freqselect.mic}
  - {from: input, to: beamformmvdr.mics}
  - {from: input, to: onlinesqa_brute.mics}
topics:
  /theta_est: {latency: 0.0, depth: 1000}
  /theta: {latency: 0.0, depth: 1000}
  /doafrequencies: {latency: 0.0, depth: 1000}
  /jackaudio: {latency: 0.0, depth: 1000}
  /jackaudio_filtered: {latency: 0.0, depth: 1000}
  /masa/brute_request: {latency: 0.0, depth: 100}
  /masa/brute_qualities: {latency: 0.0, depth: 100}
