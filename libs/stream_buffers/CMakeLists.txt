# Real-time buffers, header-only and pure (no transport, no threads of their own): the lock-free
# single-producer/single-consumer slot ring of the live host and the DDS→JACK bridge's jitter buffer.
add_library(masa_stream_buffers INTERFACE)
add_library(masa::stream_buffers ALIAS masa_stream_buffers)
target_include_directories(masa_stream_buffers INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}/include")
