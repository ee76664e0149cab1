#include "masa/runtime/offline_executor.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

namespace masa::rt {

OfflineExecutor::OfflineExecutor(Graph& graph, LogFn warn) : graph_(graph), warn_(std::move(warn)) {
  size_t largest = 0;
  for (auto& q : graph_.topics) largest = std::max(largest, q->type().size);
  // Aligned storage for one message of any type used by the set.
  scratch_.resize((largest + sizeof(std::max_align_t) - 1) / sizeof(std::max_align_t));
  for (auto& h : graph_.agents) {
    h->agent().attach_clock(this);
    for (auto& p : h->declaration().publishers()) p->bind(this, p->topic_index(), p->resolved_topic());
  }
}

OfflineExecutor::~OfflineExecutor() {
  if (started_) {
    try {
      stop();
    } catch (...) {
    }
  }
}

void OfflineExecutor::start(const ConfigureContext& base) {
  for (auto& h : graph_.agents) {
    ConfigureContext ctx = base;
    ctx.instance_name = h->name();
    ctx.array = graph_.array ? &*graph_.array : nullptr;
    try {
      h->agent().configure(ctx);
    } catch (const ConfigError& e) {
      throw ConfigError(h->name() + ": " + e.what());
    } catch (const std::exception& e) {
      throw ConfigError(h->name() + ": configure failed: " + e.what());
    }
  }
  timer_next_due_.clear();
  timer_count_.clear();
  for (auto& h : graph_.agents) {
    std::vector<int64_t> due, count;
    for (auto& t : h->declaration().timers()) {
      if (!(t.period_seconds() > 0)) throw ConfigError(h->name() + ": timer '" + t.name() + "' has no positive period");
      due.push_back(seconds_to_samples(t.period_seconds()));
      count.push_back(1);
    }
    timer_next_due_.push_back(std::move(due));
    timer_count_.push_back(std::move(count));
  }
  for (auto& h : graph_.agents) h->agent().activate();
  started_ = true;
}

void OfflineExecutor::stop() {
  if (!started_) return;
  started_ = false;
  for (auto& h : graph_.agents) h->agent().deactivate();
  report_warnings();
}

void OfflineExecutor::publish(int topic_index, const void* message) {
  TopicQueue& q = *graph_.topics[static_cast<size_t>(topic_index)];
  TopicQueue::Entry e;
  // Published while block k runs: stamped at the end of block k.
  e.published = TimePoint{(block_index_ + 1) * kBlockFrames};
  e.due_sample = e.published.sample + seconds_to_samples(q.settings().latency_s);
  e.sequence = q.next_sequence();
  e.publisher = current_;
  if (current_ != nullptr) ++current_->stats().messages_published;
  if (observer_ != nullptr) observer_->on_published(q, message, e);
  if (q.subscribers().empty()) return;  // nobody to deliver to; recorded above
  if (!q.push(message, e)) {
    for (auto& s : q.subscribers()) ++s.host->stats().messages_dropped;
  }
}

void OfflineExecutor::deliver_due(int64_t tick_start) {
  for (auto& qp : graph_.topics) {
    TopicQueue& q = *qp;
    while (!q.empty() && q.front_entry().due_sample <= tick_start) {
      const TopicQueue::Entry entry = q.front_entry();
      MessageInfo info{entry.published, TimePoint{tick_start}, entry.sequence};
      // Take it out before delivering: a callback may publish to this same topic.
      std::memcpy(static_cast<void*>(scratch_.data()), q.front_message(), q.type().size);
      q.pop();
      for (auto& s : q.subscribers()) {
        current_ = s.host;
        ++s.host->stats().messages_received;
        const auto t0 = std::chrono::steady_clock::now();
        s.subscription->deliver(scratch_.data(), info);
        s.host->stats().callback_seconds_total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
      current_ = nullptr;
    }
  }
}

void OfflineExecutor::fire_timers(int64_t tick_start) {
  for (size_t a = 0; a < graph_.agents.size(); ++a) {
    auto& h = *graph_.agents[a];
    auto& timers = h.declaration().timers();
    size_t ti = 0;
    for (auto& t : timers) {
      while (timer_next_due_[a][ti] <= tick_start) {
        current_ = &h;
        ++h.stats().timer_fires;
        const auto t0 = std::chrono::steady_clock::now();
        t.fire(TimePoint{tick_start});
        h.stats().callback_seconds_total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        ++timer_count_[a][ti];
        // Due times from the count, not by accumulation, so they never drift.
        timer_next_due_[a][ti] = seconds_to_samples(t.period_seconds() * static_cast<double>(timer_count_[a][ti]));
      }
      ++ti;
    }
  }
  current_ = nullptr;
}

void OfflineExecutor::move_audio(AudioEdge& e, std::span<const float* const> input) {
  const int nch = static_cast<int>(e.channels.size());
  const float* src_ch[64];
  int src_frames = kBlockFrames;
  for (int k = 0; k < nch && k < 64; ++k) {
    const int c = e.channels[static_cast<size_t>(k)];
    if (e.source_agent < 0) {
      src_ch[k] = input[static_cast<size_t>(c)];
    } else {
      const AudioOutput& out = *e.source_port;
      src_ch[k] = out.channel(c).data();
      src_frames = out.frames();
    }
  }
  fill_edge(e, src_ch, src_frames);
}

void OfflineExecutor::step(std::span<const float* const> input) {
  const int64_t tick_start = block_index_ * kBlockFrames;
  now_ = TimePoint{tick_start};
  deliver_due(tick_start);
  fire_timers(tick_start);
  const Block block{TimePoint{tick_start}, kBlockFrames};
  size_t edge = 0;
  for (size_t a = 0; a < graph_.agents.size(); ++a) {
    auto& h = *graph_.agents[a];
    while (edge < graph_.edges.size() && graph_.edges[edge].dest_agent == static_cast<int>(a)) {
      move_audio(graph_.edges[edge], input);
      ++edge;
    }
    for (auto& out : h.declaration().outputs()) {
      out->set_frames(out->rate() == kSampleRate ? kBlockFrames : 0);
    }
    current_ = &h;
    const auto t0 = std::chrono::steady_clock::now();
    h.agent().process(block);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    auto& st = h.stats();
    ++st.process_calls;
    st.process_seconds_total += dt;
    st.process_seconds_max = std::max(st.process_seconds_max, dt);
  }
  current_ = nullptr;
  if (observer_ != nullptr) observer_->on_block_done(graph_, block);
  ++block_index_;
  report_warnings();
}

size_t PlanarSignal::read(std::span<float* const> planar) {
  const size_t total = static_cast<size_t>(frames());
  const size_t n = std::min<size_t>(kBlockFrames, total - at_);
  for (size_t c = 0; c < channels_.size(); ++c)
    std::copy_n(channels_[c].begin() + static_cast<std::ptrdiff_t>(at_), n, planar[c]);
  at_ += n;
  return n;
}

void OfflineExecutor::run(BlockSource& source, const std::function<void(double)>& progress) {
  const auto nch = static_cast<size_t>(source.channels());
  const int64_t total = source.frames();
  std::vector<std::vector<float>> block(nch, std::vector<float>(kBlockFrames, 0.0f));
  std::vector<float*> ptrs(nch);
  std::vector<const float*> cptrs(nch);
  for (size_t c = 0; c < nch; ++c) cptrs[c] = ptrs[c] = block[c].data();
  int64_t done = 0;
  for (size_t n; (n = source.read(ptrs)) > 0;) {
    for (auto& b : block) std::fill(b.begin() + static_cast<std::ptrdiff_t>(n), b.end(), 0.0f);
    step(cptrs);
    done += static_cast<int64_t>(n);
    if (progress && total > 0) progress(static_cast<double>(done) / static_cast<double>(total));
  }
}

void OfflineExecutor::run(std::span<const std::vector<float>> channels, const std::function<void(double)>& progress) {
  PlanarSignal source(channels);
  run(source, progress);
}

void OfflineExecutor::report_warnings() {
  if (!warn_) return;
  for (auto& h : graph_.agents) {
    for (auto& w : h->declaration().warnings()) {
      if (w.take_first_report()) warn_(h->name() + ": " + w.text() + " (further occurrences are counted)");
    }
  }
}

}  // namespace masa::rt
