# A target talker walking 60° around the array in 20 s (-30° to +30° at 1.2 m, 3°/s) and a
# static interfering talker at 120°, in the paper's room (RT60 0.25 s).
description: target sweeping -30° to +30° in 20 s, static interferer at 120°; RT60 0.25 s; 20 s
seed: 1
duration_s: 20
array: aira3
array_position: [2.45, 2.05, 1.2]
room:
  size: [5.2, 4.3, 2.8]
  rt60: 0.25
noise:
  sensor_snr_db: 40
sources:
  - {id: target, role: target, class: speech, voice: ru, azimuth: [[0, -30], [20, 30]], distance: 1.2, level_db: 0}
  - {id: interferer, role: interferer, class: speech, voice: ru, azimuth: 120, distance: 1.4, level_db: 0}
