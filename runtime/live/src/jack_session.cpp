#include "masa/live/jack_session.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>

#include "masa/stream_buffers/spsc_ring.hpp"
#include "masa/runtime/agent.hpp"

namespace masa::live {
using buffers::SpscSlots;

jack_client_t* open_jack_client(const std::string& name) {
  jack_status_t status{};
  jack_client_t* c = jack_client_open(name.c_str(), JackNoStartServer, &status);
  if (c == nullptr) {
    const char* server = std::getenv("JACK_DEFAULT_SERVER");
    throw rt::ConfigError(std::string("cannot connect to the JACK server '") + (server ? server : "default") +
                          "': is jackd running (e.g. jackd -d alsa -r 48000 -p 1024)?");
  }
  const auto rate = jack_get_sample_rate(c);
  const auto period = jack_get_buffer_size(c);
  if (rate != static_cast<jack_nframes_t>(rt::kSampleRate) || period != static_cast<jack_nframes_t>(rt::kBlockFrames)) {
    jack_client_close(c);
    throw rt::ConfigError("the JACK server runs at " + std::to_string(rate) + " Hz with " + std::to_string(period) +
                          "-frame periods; MASA needs 48000 Hz and 1024 frames (jackd -r 48000 -p 1024)");
  }
  return c;
}

std::string jack_connect_ports(jack_client_t* client, const std::string& from, const std::string& to) {
  const int rc = jack_connect(client, from.c_str(), to.c_str());
  if (rc == 0 || rc == EEXIST) return "";
  return "cannot connect JACK port " + from + " to " + to + " (do both ports exist?)";
}

std::vector<std::string> jack_find_ports(jack_client_t* client, const std::string& pattern, unsigned long flags) {
  std::vector<std::string> out;
  const char** ports = jack_get_ports(client, pattern.c_str(), JACK_DEFAULT_AUDIO_TYPE, flags);
  if (ports == nullptr) return out;
  for (const char** p = ports; *p != nullptr; ++p) out.emplace_back(*p);
  jack_free(ports);
  return out;
}

namespace {
extern "C" int player_cb(jack_nframes_t n, void* arg) { return static_cast<FilePlayer*>(arg)->process(n); }
extern "C" int player_xrun_cb(void* arg) {
  static_cast<FilePlayer*>(arg)->count_xrun();
  return 0;
}
extern "C" void player_shutdown_cb(void* arg) { static_cast<FilePlayer*>(arg)->mark_server_gone(); }
extern "C" int recorder_cb(jack_nframes_t n, void* arg) { return static_cast<PortRecorder*>(arg)->process(n); }
extern "C" int recorder_xrun_cb(void* arg) {
  static_cast<PortRecorder*>(arg)->count_xrun();
  return 0;
}
extern "C" void recorder_shutdown_cb(void* arg) { static_cast<PortRecorder*>(arg)->mark_server_gone(); }
}  // namespace

FilePlayer::FilePlayer(const std::string& client_name, audio_io::AudioData audio, bool loop)
    : audio_(std::move(audio)), loop_(loop) {
  if (audio_.sample_rate != rt::kSampleRate) throw rt::ConfigError("FilePlayer needs 48 kHz audio");
  client_ = open_jack_client(client_name);
  for (int c = 0; c < audio_.channels; ++c) {
    const std::string name = "out_" + std::to_string(c + 1);
    jack_port_t* p = jack_port_register(client_, name.c_str(), JACK_DEFAULT_AUDIO_TYPE, JackPortIsOutput, 0);
    if (p == nullptr) throw rt::ConfigError("JACK: cannot register port " + name);
    ports_.push_back(p);
    port_names_.push_back(jack_port_name(p));
  }
  jack_set_process_callback(client_, player_cb, this);
  jack_set_xrun_callback(client_, player_xrun_cb, this);
  jack_on_shutdown(client_, player_shutdown_cb, this);
}

FilePlayer::~FilePlayer() {
  if (client_ != nullptr) {
    if (!server_gone()) jack_deactivate(client_);
    jack_client_close(client_);
  }
}

void FilePlayer::start() {
  if (jack_activate(client_) != 0) throw rt::ConfigError("JACK: cannot activate the player");
}

std::string FilePlayer::connect(const std::string& own_port, const std::string& to) {
  return jack_connect_ports(client_, own_port, to);
}

int FilePlayer::process(jack_nframes_t n) {
  const int64_t total = audio_.frames();
  int64_t pos = position_.load(std::memory_order_relaxed);
  const auto nch = static_cast<size_t>(audio_.channels);
  for (size_t c = 0; c < ports_.size(); ++c) {
    auto* dst = static_cast<float*>(jack_port_get_buffer(ports_[c], n));
    int64_t p = pos;
    for (jack_nframes_t f = 0; f < n; ++f) {
      if (p >= total && loop_) p = 0;
      dst[f] = p < total ? audio_.samples[static_cast<size_t>(p) * nch + c] : 0.0f;
      ++p;
    }
  }
  pos += n;
  if (loop_ && pos >= total) pos -= total;
  position_.store(std::min(pos, loop_ ? pos : total), std::memory_order_relaxed);
  if (!loop_ && pos >= total) finished_.store(true);
  return 0;
}

struct PortRecorder::Ring {
  explicit Ring(size_t channels) : slots(channels * rt::kBlockFrames * sizeof(float) + sizeof(int64_t), 256) {}
  SpscSlots slots;  // 256 periods = 5.5 s of slack for the disk
};

PortRecorder::PortRecorder(const std::string& client_name, const std::vector<std::string>& sources,
                           const std::filesystem::path& out)
    : sources_(sources) {
  if (sources_.empty()) throw rt::ConfigError("no JACK port to record");
  client_ = open_jack_client(client_name);
  for (size_t c = 0; c < sources_.size(); ++c) {
    if (jack_port_by_name(client_, sources_[c].c_str()) == nullptr) {
      jack_client_close(client_);
      client_ = nullptr;
      throw rt::ConfigError("--port " + sources_[c] + ": no such JACK port");
    }
    const std::string name = "in_" + std::to_string(c + 1);
    jack_port_t* p = jack_port_register(client_, name.c_str(), JACK_DEFAULT_AUDIO_TYPE, JackPortIsInput, 0);
    if (p == nullptr) throw rt::ConfigError("JACK: cannot register port " + name);
    ports_.push_back(p);
  }
  ring_ = std::make_unique<Ring>(sources_.size());
  writer_ = std::make_unique<audio_io::WavWriter>(out, rt::kSampleRate, static_cast<int>(sources_.size()));
  jack_set_process_callback(client_, recorder_cb, this);
  jack_set_xrun_callback(client_, recorder_xrun_cb, this);
  jack_on_shutdown(client_, recorder_shutdown_cb, this);
}

PortRecorder::~PortRecorder() {
  try {
    stop();
  } catch (...) {
  }
  if (client_ != nullptr) jack_client_close(client_);
}

void PortRecorder::start() {
  running_ = true;
  thread_ = std::thread([this] {
    const size_t nch = sources_.size();
    std::vector<float> inter(nch * rt::kBlockFrames);
    auto drain = [&] {
      while (const void* s = ring_->slots.read_slot()) {
        const auto frames = *static_cast<const int64_t*>(s);
        const auto* planar = reinterpret_cast<const float*>(static_cast<const int64_t*>(s) + 1);
        for (int64_t f = 0; f < frames; ++f)
          for (size_t c = 0; c < nch; ++c) inter[static_cast<size_t>(f) * nch + c] = planar[c * rt::kBlockFrames + static_cast<size_t>(f)];
        writer_->write(inter.data(), frames);
        frames_written_.fetch_add(frames);
        ring_->slots.release();
      }
    };
    while (running_) {
      drain();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    drain();
  });
  if (jack_activate(client_) != 0) throw rt::ConfigError("JACK: cannot activate the recorder");
  for (size_t c = 0; c < sources_.size(); ++c) {
    const std::string err = jack_connect_ports(client_, sources_[c], jack_port_name(ports_[c]));
    if (!err.empty()) throw rt::ConfigError(err);
  }
}

void PortRecorder::stop() {
  if (client_ != nullptr && !server_gone()) jack_deactivate(client_);
  if (running_.exchange(false) && thread_.joinable()) thread_.join();
  if (writer_) writer_->close();
}

int PortRecorder::process(jack_nframes_t n) {
  void* s = ring_->slots.write_slot();
  if (s == nullptr) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return 0;
  }
  const auto frames = static_cast<int64_t>(std::min<jack_nframes_t>(n, rt::kBlockFrames));
  *static_cast<int64_t*>(s) = frames;
  auto* planar = reinterpret_cast<float*>(static_cast<int64_t*>(s) + 1);
  for (size_t c = 0; c < ports_.size(); ++c) {
    std::memcpy(planar + c * rt::kBlockFrames, jack_port_get_buffer(ports_[c], n), static_cast<size_t>(frames) * sizeof(float));
  }
  ring_->slots.commit();
  return 0;
}

}  // namespace masa::live
