# Random scenes for training and sweeps: everything below is drawn from the seed
# (`masa sim --preset random --seed N`). Voices default to the training ones (en, es, fr, it);
# ru is held out for evaluation. Ranges are [min, max], drawn uniformly.
description: random room, array placement, talkers, urban interference and noise from the seed
generator: random
seed: 1
array: aira3
random:
  duration_s: 10
  voices: [en, es, fr, it]
  speech_subset: all
  room_size: [[3.0, 10.0], [3.0, 8.0], [2.4, 4.0]]
  rt60: [0.15, 0.9]
  anechoic_probability: 0.05
  array_height: [0.8, 1.6]
  wall_margin: 0.5
  distance: [0.7, 2.5]
  height: [-0.3, 0.5]
  speech_interferers: [0, 2]
  urban_probability: 0.7
  urban_classes: [car_horn, siren, dog_bark, gun_shot, drilling, engine_idling]
  interferer_level_db: [-6, 6]
  urban_level_db: [-20, -6]
  min_separation_deg: 20
  moving_probability: 0.2
  moving_sweep_deg: [20, 90]
  diffuse_probability: 0.5
  diffuse_types: [white, pink, babble]
  diffuse_snr_db: [5, 30]
  sensor_snr_db: [30, 60]
