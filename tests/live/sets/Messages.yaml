# Test set without audio: a DOA source and a counting sink, for message-only runs (--no-jack).
name: Messages
description: a DOA source and a counting sink
agents:
  - name: test_doa_source
    params: {period: 0.05}
  - name: test_doa_sink
