#include "stats_publisher.hpp"

#include <algorithm>
#include <string>

#include "masa/runtime/time.hpp"

namespace masa::cli {

namespace {
template <size_t N>
void set_text(msg::FixedVector<char, N>& v, const std::string& s) {
  v.assign({s.data(), std::min(s.size(), N)});
}
}  // namespace

msg::ProcessStats process_stats_message(const nlohmann::json& st) {
  msg::ProcessStats m;
  set_text(m.process, st.value("client", std::string()));
  m.periods = st.value("periods", uint64_t{0});
  m.xruns = st.value("xruns", uint64_t{0});
  for (const auto& a : st.value("agents", nlohmann::json::array())) {
    if (m.agents.size() == m.agents.capacity()) break;
    msg::AgentTiming t;
    set_text(t.name, a.value("name", std::string()));
    t.process_calls = a.value("process_calls", uint64_t{0});
    t.process_ms_mean = static_cast<float>(a.value("process_ms_mean", 0.0));
    t.process_ms_max = static_cast<float>(a.value("process_ms_max", 0.0));
    t.dropped_periods = a.value("dropped_periods", uint64_t{0});
    t.messages_dropped = a.value("messages_dropped", uint64_t{0});
    t.output_underruns = a.value("output_underruns", uint64_t{0});
    m.agents.push_back(t);
  }
  m.header.stamp = msg::sample_clock_to_time(static_cast<int64_t>(m.periods) * rt::kBlockFrames);
  return m;
}

std::function<void(const nlohmann::json&)> stats_publisher(dds::DdsTransport& dds) {
  const int writer = dds.add_writer(kStatsTopic, msg::ProcessStats::kRosType);
  return [&dds, writer](const nlohmann::json& st) {
    const msg::ProcessStats m = process_stats_message(st);
    dds.write(writer, &m);
  };
}

}  // namespace masa::cli
