# 8SoundsUSB interface on a cardboard triangle.
# Frame: x front, y left, z up (metres); directions are seen from the centroid of the mics
# (docs/design.md §2.2), mic0 is the phase reference.
name: 8soundusb_carboard
mics:
  - [0.0, 0.0, 0.0]
  - [0.0, -0.21, 0.0]
  - [-0.181, -0.105, 0.0]
