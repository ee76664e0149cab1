# The paper scene's room, array, voices and levels with the target at -10° (the quality
# estimator's steering sweeps: its estimate must peak near the target wherever the target is),
# the interfering talker 90° from the target and the car horn 135° on the other side.
# 30 s x 2 = 60 s at 48 kHz. `masa sim --spec configs/scenes/steering/target_m10.yaml --out DIR`.
description: target talker at -10°, interfering talker at 80°, car horn at -145°; RT60 0.25 s; 30 s x 2
seed: 1
duration_s: 30
repeat: 2
array: aira3
array_position: [2.45, 2.05, 1.2]
room:
  size: [5.2, 4.3, 2.8]
  rt60: 0.25
noise:
  sensor_snr_db: 40
sources:
  - {id: target, role: target, class: speech, voice: ru, azimuth: -10, distance: 1.2, height: 0.0, level_db: 0}
  - {id: interferer, role: interferer, class: speech, voice: ru, azimuth: 80, distance: 1.3, height: 0.0, level_db: 0}
  - {id: horn, role: interferer, class: car_horn, azimuth: -145, distance: 1.5, height: 0.0, level_db: -12}
