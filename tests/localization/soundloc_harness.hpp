#pragma once
// Runs the soundloc agent on planar test signals through the offline executor and keeps what it
// publishes.
#include <string>
#include <vector>

#include "masa/runtime/graph.hpp"
#include "masa/runtime/offline_executor.hpp"

namespace masa::test {

struct SoundLocRun : rt::OfflineObserver {
  struct Stamped {
    double t;
    msg::Tracks tracks;
  };
  std::vector<Stamped> tracks;
  std::vector<std::pair<double, msg::DOA>> theta;
  void on_published(const rt::TopicQueue& q, const void* m, const rt::TopicQueue::Entry& e) override {
    if (q.name() == "/masa/tracks") tracks.push_back({e.published.seconds(), *static_cast<const msg::Tracks*>(m)});
    if (q.name() == "/theta_est") theta.emplace_back(e.published.seconds(), *static_cast<const msg::DOA*>(m));
  }
};

inline std::string soundloc_set(const std::string& array = "aira3", const std::string& params = "{}") {
  return "name: t\narray: " + array + "\nagents:\n  - {name: soundloc, params: " + params +
         "}\naudio:\n  - {from: input, to: soundloc.mics}\n";
}

// Delivers a /doafrequencies message straight to the agent's subscription.
inline void send_frequencies(rt::AgentHost& h, const std::vector<float>& w) {
  msg::Frequencies f;
  for (float v : w) f.w.push_back(v);
  f.size = static_cast<uint16_t>(f.w.size());
  for (auto& s : h.declaration().subscriptions())
    if (s->topic() == "/doafrequencies") s->deliver(&f, rt::MessageInfo{});
}

}  // namespace masa::test
