# soundloc alone: localization and tracking, for evaluation (tests/localization/soundloc_eval).
name: SoundLoc
description: soundloc on its own; /theta_est and /masa/tracks are the outputs
array: aira3
agents:
  - name: soundloc
    params: {max_sources: 3}
audio:
  - {from: input, to: soundloc.mics}
topics:
  /doafrequencies: {latency: 0.0, depth: 1000}
