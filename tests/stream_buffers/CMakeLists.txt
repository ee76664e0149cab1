masa_test(stream_buffers_test SOURCES spsc_ring_test.cpp jitter_buffer_test.cpp DEPS masa::stream_buffers Threads::Threads LABELS unit)
