#pragma once
// JACK clients of the command line: a file player (`masa play`, the paper's evaluation method:
// a multichannel file fed into JACK in real time) and a port recorder (`masa record`). Both
// callbacks only copy: the player's file is in memory before activation, the recorder hands
// periods to a writer thread through a lock-free ring.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <jack/jack.h>

#include "masa/audio_io/wav_file.hpp"

namespace masa::live {

// Opens a client on the running server (never starts one) and checks 48 kHz / 1024 frames.
// Throws rt::ConfigError with a message for the user.
jack_client_t* open_jack_client(const std::string& name);
// Connects from → to; "" or the reason it failed. An existing connection is fine.
std::string jack_connect_ports(jack_client_t* client, const std::string& from, const std::string& to);
// Full names of the ports matching a regex (jack_get_ports semantics).
std::vector<std::string> jack_find_ports(jack_client_t* client, const std::string& pattern, unsigned long flags);

class FilePlayer {
 public:
  // `audio` must be 48 kHz (resample before). One output port out_1..out_C per channel.
  FilePlayer(const std::string& client_name, audio_io::AudioData audio, bool loop = false);
  ~FilePlayer();
  void start();  // activates; playing begins at the next period
  bool finished() const { return finished_.load(); }
  int64_t frames_played() const { return position_.load(); }
  uint64_t xruns() const { return xruns_.load(); }
  const std::vector<std::string>& ports() const { return port_names_; }
  std::string connect(const std::string& own_port, const std::string& to);
  int process(jack_nframes_t n);
  void count_xrun() { xruns_.fetch_add(1); }
  // The JACK server stopped (jack_on_shutdown): nothing more will be played.
  bool server_gone() const { return server_gone_.load(); }
  void mark_server_gone() { server_gone_.store(true); }

 private:
  jack_client_t* client_ = nullptr;
  audio_io::AudioData audio_;
  bool loop_;
  std::vector<jack_port_t*> ports_;
  std::vector<std::string> port_names_;
  std::atomic<int64_t> position_{0};
  std::atomic<bool> finished_{false}, server_gone_{false};
  std::atomic<uint64_t> xruns_{0};
};

class PortRecorder {
 public:
  // Records `sources` (full JACK port names) into a float WAV at 48 kHz, one channel each.
  PortRecorder(const std::string& client_name, const std::vector<std::string>& sources, const std::filesystem::path& out);
  ~PortRecorder();
  void start();
  void stop();  // flushes and closes the file
  int64_t frames_written() const { return frames_written_.load(); }
  uint64_t dropped_periods() const { return dropped_.load(); }
  uint64_t xruns() const { return xruns_.load(); }
  int process(jack_nframes_t n);
  void count_xrun() { xruns_.fetch_add(1); }
  // The JACK server stopped: what was recorded so far is still written by stop().
  bool server_gone() const { return server_gone_.load(); }
  void mark_server_gone() { server_gone_.store(true); }

 private:
  struct Ring;
  jack_client_t* client_ = nullptr;
  std::vector<std::string> sources_;
  std::vector<jack_port_t*> ports_;
  std::unique_ptr<Ring> ring_;
  std::unique_ptr<audio_io::WavWriter> writer_;
  std::thread thread_;
  std::atomic<bool> running_{false}, server_gone_{false};
  std::atomic<int64_t> frames_written_{0};
  std::atomic<uint64_t> dropped_{0}, xruns_{0};
};

}  // namespace masa::live
