# DOACorrection with the mix variants: the beamformer also estimates the interference and
# lstmmaskmix enhances from both (demucsmix in the reference; docs/results/models.md says why not here). As shipped by the reference, without freqselect.
name: DOACorrectionMix
description: DOACorrection with phasemix + lstmmaskmix
array: aira3
agents:
  - name: soundloc
    params: {max_sources: 3}
  - name: doaoptimizer
    params: {eta: 0.3, wait_for_qual: 1.5, merge_doas: true, quality_type: stoi, opt_correction: true, waiting_doa: 15.0}
  - name: beamformphasemix
    params: {min_phase: 20.0, mag_mult: 0.1, mag_threshold: 0.0001, initial_doa: 15.0}
  - name: lstmmaskmix
  - name: onlinesqa
    params: {hop: 1.5, window: 3.0, stoi_alpha: 0.1, min_speech_share: 0.75}
audio:
  - {from: input, to: soundloc.mics}
  - {from: input, to: beamformphasemix.mics}
topics:
  /theta_est: {latency: 0.0, depth: 1000}
  /theta: {latency: 0.0, depth: 1000}
  /jackaudiostereo: {latency: 0.0, depth: 1000, channels: 2}
  /jackaudio_filtered: {latency: 0.0, depth: 1000}
  /STOI: {latency: 0.0, depth: 1000}
