# AIRA "noisy" recordings: the same triangle with side 0.21 m.
name: aira3_noisy
mics:
  - [0.0, 0.0, 0.0]
  - [0.0, -0.21, 0.0]
  - [-0.182, -0.105, 0.0]
