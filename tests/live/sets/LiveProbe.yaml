# Test set for the live executor and the coordinator: audio through an agent, topics between agents.
name: LiveProbe
description: block probe on the mics, a DOA source and a counting sink
array: aira3
agents:
  - name: test_block_probe
  - name: test_doa_source
    params: {period: 0.05}
  - name: test_doa_sink
audio:
  - {from: input, to: test_block_probe.in}
