# The paper's two talkers with a siren (wail and yelp sweeps) from -120° instead of the horn.
description: target at 0°, interferer at 90°, siren at -120°; RT60 0.25 s; 30 s
seed: 1
duration_s: 30
array: aira3
array_position: [2.45, 2.05, 1.2]
room:
  size: [5.2, 4.3, 2.8]
  rt60: 0.25
noise:
  sensor_snr_db: 40
sources:
  - {id: target, role: target, class: speech, voice: ru, azimuth: 0, distance: 1.2, level_db: 0}
  - {id: interferer, role: interferer, class: speech, voice: ru, azimuth: 90, distance: 1.3, level_db: 0}
  - {id: siren, role: interferer, class: siren, azimuth: -120, distance: 1.6, level_db: -16}
