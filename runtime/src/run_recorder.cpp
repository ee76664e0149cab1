#include "masa/runtime/run_recorder.hpp"

#include <cstring>

#include "masa/runtime/topic_type.hpp"

namespace masa::rt {

std::string RunRecorder::file_stem(const std::string& topic) {
  std::string s = topic;
  while (!s.empty() && s.front() == '/') s.erase(s.begin());
  for (char& c : s)
    if (c == '/') c = '_';
  return s.empty() ? "unnamed" : s;
}

RunRecorder::RunRecorder(const std::filesystem::path& dir, const Graph& graph) : dir_(dir) {
  std::filesystem::create_directories(dir_ / "audio");
  std::filesystem::create_directories(dir_ / "topics");
  for (const auto& h : graph.agents) {
    for (const auto& out : h->declaration().outputs()) {
      outputs_[out.get()] = std::make_unique<audio_io::WavWriter>(dir_ / "audio" / (h->name() + "." + out->name() + ".wav"),
                                                                   out->rate(), out->channels());
    }
  }
  for (const auto& q : graph.topics) {
    TopicFiles& f = topics_[q->name()];
    const auto stem = file_stem(q->name());
    f.jsonl.open(dir_ / "topics" / (stem + ".jsonl"));
    if (!f.jsonl) throw ConfigError((dir_ / "topics" / (stem + ".jsonl")).string() + ": cannot create");
    if (std::strcmp(q->type().ros_type, msg::JackAudio::kRosType) == 0) {
      f.wav = std::make_unique<audio_io::WavWriter>(dir_ / "topics" / (stem + ".wav"), 16000, q->settings().audio_channels);
    }
  }
}

void RunRecorder::on_published(const TopicQueue& topic, const void* message, const TopicQueue::Entry& entry) {
  TopicFiles& f = topics_[topic.name()];
  nlohmann::json line;
  line["t"] = entry.published.seconds();
  line["sample"] = entry.published.sample;
  line["seq"] = entry.sequence;
  line["publisher"] = entry.publisher != nullptr ? entry.publisher->name() : "";
  if (f.wav) {
    const auto* a = static_cast<const msg::JackAudio*>(message);
    nlohmann::json m = topic.type().to_json(message);
    m.erase("data");
    m["data_offset"] = f.samples;
    line["msg"] = m;
    const int ch = topic.settings().audio_channels;
    f.wav->write(a->data.data(), static_cast<int64_t>(a->data.size()) / ch);
    f.samples += static_cast<int64_t>(a->data.size()) / ch;
  } else {
    line["msg"] = topic.type().to_json(message);
  }
  f.jsonl << line.dump() << '\n';
}

void RunRecorder::on_block_done(const Graph& graph, const Block&) {
  for (const auto& h : graph.agents) {
    for (const auto& out : h->declaration().outputs()) {
      const int ch = out->channels();
      const int n = out->frames();
      interleave_.resize(static_cast<size_t>(ch) * static_cast<size_t>(n));
      for (int c = 0; c < ch; ++c) {
        const auto x = static_cast<const AudioBuffer&>(*out).channel(c);
        for (int i = 0; i < n; ++i) interleave_[static_cast<size_t>(i * ch + c)] = x[static_cast<size_t>(i)];
      }
      outputs_[out.get()]->write(interleave_.data(), n);
    }
  }
}

void RunRecorder::close() {
  for (auto& [k, w] : outputs_) w->close();
  for (auto& [k, f] : topics_) {
    f.jsonl.close();
    if (f.wav) f.wav->close();
  }
}

}  // namespace masa::rt
