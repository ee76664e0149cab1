#pragma once
// Writes what an offline run produces into a directory:
//   audio/AGENT.PORT.wav       every audio output port, at its own rate
//   topics/NAME.jsonl          every message as {"t", "sample", "seq", "publisher", "msg"}
//   topics/NAME.wav            the samples of JackAudio topics (16 kHz, `channels` of the topic)
// JackAudio lines omit `data` (it is in the WAV) and give its offset there instead.
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include "masa/audio_io/wav_file.hpp"
#include "masa/runtime/offline_executor.hpp"

namespace masa::rt {

class RunRecorder : public OfflineObserver {
 public:
  RunRecorder(const std::filesystem::path& dir, const Graph& graph);
  void on_published(const TopicQueue& topic, const void* message, const TopicQueue::Entry& entry) override;
  void on_block_done(const Graph& graph, const Block& block) override;
  void close();
  static std::string file_stem(const std::string& topic);  // "/masa/tracks" → "masa_tracks"

 private:
  struct TopicFiles {
    std::ofstream jsonl;
    std::unique_ptr<audio_io::WavWriter> wav;
    int64_t samples = 0;
  };
  std::filesystem::path dir_;
  std::map<std::string, TopicFiles> topics_;
  std::map<const AudioOutput*, std::unique_ptr<audio_io::WavWriter>> outputs_;
  std::vector<float> interleave_;
};

}  // namespace masa::rt
