# Brute with the mix variants: MVDR also estimates the interference and lstmmaskmix enhances from
# both (the reference: musemix, not available). The candidates are scored on the target beam.
name: BruteMix
description: Brute with MVDR mix + lstmmaskmix (the interference estimate feeds the enhancer)
array: aira3
agents:
  - name: soundloc
    params: {max_sources: 3}
  - name: freqselect
    params: {time_between_predictions: 0.5}
  - name: doaoptimizer_brute
    params: {wait_for_qual: 0.25, range_initial: 15.0, range_final: 15.0, steps: 5, max_iterations: 50, merge_doas: true,
             quality_type: stoi, waiting_doa: 15.0}
  - name: beamformmvdrmix
    params: {initial_doa: 15.0}
  - name: lstmmaskmix
  - name: onlinesqa_brute
    params: {window: 3.0, method: mvdr}
audio:
  - {from: input, to: soundloc.mics}
  - {from: "input[0]", to: freqselect.mic}
  - {from: input, to: beamformmvdrmix.mics}
  - {from: input, to: onlinesqa_brute.mics}
topics:
  /theta_est: {latency: 0.0, depth: 1000}
  /theta: {latency: 0.0, depth: 1000}
  /doafrequencies: {latency: 0.0, depth: 1000}
  /jackaudiostereo: {latency: 0.0, depth: 1000, channels: 2}
  /jackaudio_filtered: {latency: 0.0, depth: 1000}
  /masa/brute_request: {latency: 0.0, depth: 100}
  /masa/brute_qualities: {latency: 0.0, depth: 100}
