# Two mics 0.342 m apart (a head-sized baseline); beamformers only, soundloc needs 3 mics.
# Frame: x front, y left, z up (metres); directions are seen from the centroid of the mics
# (docs/design.md §2.2), mic0 is the phase reference.
name: binaural
mics:
  - [0.0, 0.0, 0.0]
  - [0.0, -0.342, 0.0]
