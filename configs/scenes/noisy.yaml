# The paper's two talkers in a livelier room (RT60 0.5 s) with spherically isotropic pink
# noise at 10 dB SNR (relative to the target's image at mic0 over its active speech).
description: target at 0°, interferer at 90°, diffuse pink noise at 10 dB SNR; RT60 0.5 s; 30 s
seed: 1
duration_s: 30
array: aira3
array_position: [2.45, 2.05, 1.2]
room:
  size: [5.2, 4.3, 2.8]
  rt60: 0.5
noise:
  diffuse: {type: pink, snr_db: 10}
  sensor_snr_db: 40
sources:
  - {id: target, role: target, class: speech, voice: ru, azimuth: 0, distance: 1.2, level_db: 0}
  - {id: interferer, role: interferer, class: speech, voice: ru, azimuth: 90, distance: 1.3, level_db: 0}
