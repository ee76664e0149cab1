# AIRA "noisy" recordings: the same triangle with side 0.21 m.
# Frame: x front, y left, z up (metres); directions are seen from the centroid of the mics
# (docs/design.md §2.2), mic0 is the phase reference.
name: aira3_noisy
mics:
  - [0.0, 0.0, 0.0]
  - [0.0, -0.21, 0.0]
  - [-0.182, -0.105, 0.0]
