# The reference authors' test bench triangle.
# Frame: x front, y left, z up (metres); directions are seen from the centroid of the mics
# (docs/design.md §2.2), mic0 is the phase reference.
name: testbench
mics:
  - [0.0, 0.0, 0.0]
  - [0.0, -0.215, 0.0]
  - [-0.160, -0.1075, 0.0]
