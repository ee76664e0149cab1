# AIRA corpus triangle (the reference config): equilateral, side 0.18 m. docs/design.md §2.1 frame:
# x = front, y = left; mic0 is the coordinates' origin and the phase reference. Directions are
# seen from the centroid of the mics (docs/design.md §2.2), wherever the origin is.
name: aira3
speed_of_sound: 343.0
mics:
  - [0.0, 0.0, 0.0]
  - [0.0, -0.18, 0.0]
  - [-0.156, -0.09, 0.0]
