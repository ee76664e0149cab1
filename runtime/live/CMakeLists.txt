# masa_live: the live executor (JACK-driven, one worker thread per agent, lock-free rings).
pkg_check_modules(JACK REQUIRED IMPORTED_TARGET GLOBAL jack)
find_package(Threads REQUIRED)
masa_library(live
  SOURCES src/live_executor.cpp src/jack_session.cpp
  DEPS masa::runtime masa::audio_io masa::stream_buffers PkgConfig::JACK Threads::Threads)
