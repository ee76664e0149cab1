# AIRA corpus triangle (the reference config): equilateral, side 0.18 m. docs/design.md §2.1 frame:
# x = front, y = left; mic0 is the origin and phase reference.
name: aira3
speed_of_sound: 343.0
mics:
  - [0.0, 0.0, 0.0]
  - [0.0, -0.18, 0.0]
  - [-0.156, -0.09, 0.0]
