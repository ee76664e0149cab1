# The reference authors' test bench triangle.
name: testbench
mics:
  - [0.0, 0.0, 0.0]
  - [0.0, -0.215, 0.0]
  - [-0.160, -0.1075, 0.0]
