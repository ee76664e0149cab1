# Input levels only: checks that a recording reaches the agents (and what `masa demo` runs
# until the paper's agents are built).
name: Levels
description: RMS and peak level of every mic
agents:
  - name: level_meter
    params: {interval: 0.5}
audio:
  - {from: input, to: level_meter.in}
