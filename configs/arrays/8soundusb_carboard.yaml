# 8SoundsUSB interface on a cardboard triangle.
name: 8soundusb_carboard
mics:
  - [0.0, 0.0, 0.0]
  - [0.0, -0.21, 0.0]
  - [-0.181, -0.105, 0.0]
