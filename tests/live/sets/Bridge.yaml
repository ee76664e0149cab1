# The JACK↔DDS bridge on its own: mic 1 → jack_read → /jackaudio (16 kHz, DDS) → jack_write →
# a 48 kHz JACK output. Run as processes (masa coord / masa agent) so the audio crosses DDS.
name: Bridge
description: JACK -> DDS -> JACK through the jitter buffer
array: aira3
agents:
  - name: jack_read
  - name: jack_write
    params: {buffer: 1.0}
    remap: {/jackaudio_filtered: /jackaudio}
audio:
  - {from: "input[0]", to: jack_read.in}
