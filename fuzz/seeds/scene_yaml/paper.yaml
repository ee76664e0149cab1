# The paper's evaluation recording, re-created (MASA §5: an AIRA recording with the target
# talker near 0° and an interfering talker near 90°, about 1-1.5 m from the aira3 triangle,
# a car horn added as an urban interference; 30 s repeated 4 times = 120 s at 48 kHz).
# Room: an office of 5.2 x 4.3 x 2.8 m with RT60 0.25 s (walls fitted to it; the measured
# T30 is in truth.json). Evaluation voice: ru (held out of training).
description: target talker at 0°, interfering talker at 90°, car horn at -135°; RT60 0.25 s; 30 s x 4
seed: 1
duration_s: 30
repeat: 4
array: aira3
array_position: [2.45, 2.05, 1.2]
room:
  size: [5.2, 4.3, 2.8]
  rt60: 0.25
noise:
  sensor_snr_db: 40
sources:
  - {id: target, role: target, class: speech, voice: ru, azimuth: 0, distance: 1.2, height: 0.0, level_db: 0}
  - {id: interferer, role: interferer, class: speech, voice: ru, azimuth: 90, distance: 1.3, height: 0.0, level_db: 0}
  - {id: horn, role: interferer, class: car_horn, azimuth: -135, distance: 1.5, height: 0.0, level_db: -12}
