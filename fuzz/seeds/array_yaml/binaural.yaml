# Two mics 0.342 m apart (a head-sized baseline); beamformers only, soundloc needs 3 mics.
name: binaural
mics:
  - [0.0, 0.0, 0.0]
  - [0.0, -0.342, 0.0]
