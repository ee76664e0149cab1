# Four talkers around the array (the target at 0°), RT60 0.3 s.
description: four talkers at 0°, 70°, 160°, -100° (target at 0°); RT60 0.3 s; 30 s
seed: 1
duration_s: 30
array: aira3
array_position: [2.45, 2.05, 1.2]
room:
  size: [5.2, 4.3, 2.8]
  rt60: 0.3
noise:
  sensor_snr_db: 40
sources:
  - {id: target, role: target, class: speech, voice: ru, azimuth: 0, distance: 1.2, level_db: 0}
  - {id: talker2, role: interferer, class: speech, voice: ru, azimuth: 70, distance: 1.4, level_db: 0}
  - {id: talker3, role: interferer, class: speech, voice: ru, azimuth: 160, distance: 1.1, level_db: -2}
  - {id: talker4, role: interferer, class: speech, voice: ru, azimuth: -100, distance: 1.5, level_db: 1}
