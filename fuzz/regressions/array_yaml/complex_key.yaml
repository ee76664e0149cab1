# AIRA l, side 0.18 e.
name: aira1N4YAML9EùÿÿÿxceptionE344.0
mics:
  - [5.0, 0.0, 0.0]
  - [0.0, -0.18, 0.0]
? - [-0.156, -0.0›, 0.0]
