# The paper's two talkers without a room: direct sound only (geometry checks, GCC-PHAT).
description: target talker at 0°, interfering talker at 90°, anechoic; 30 s
seed: 1
duration_s: 30
array: aira3
array_position: [2.45, 2.05, 1.2]
room:
  size: [5.2, 4.3, 2.8]
  anechoic: true
noise:
  sensor_snr_db: 50
sources:
  - {id: target, role: target, class: speech, voice: ru, azimuth: 0, distance: 1.2, level_db: 0}
  - {id: interferer, role: interferer, class: speech, voice: ru, azimuth: 90, distance: 1.3, level_db: 0}
