#pragma once
// The offline executor: one thread, a simulated sample clock driven by the input. Each block:
//   1. deliver the messages due (published in earlier blocks, FIFO per topic, topics in order);
//   2. fire the timers due, agent by agent;
//   3. run process() of every agent in audio order, moving audio along the edges.
// A message published while block k runs is due at (k+1)·1024 + latency samples and is
// delivered at the start of the first block that begins at or after that. Same input and set ⇒
// bit-identical outputs.
#include <cstddef>
#include <functional>
#include <span>
#include <string>

#include "masa/runtime/graph.hpp"

namespace masa::rt {

class OfflineObserver {
 public:
  virtual ~OfflineObserver() = default;
  virtual void on_published(const TopicQueue&, const void* /*message*/, const TopicQueue::Entry&) {}
  virtual void on_block_done(const Graph&, const Block&) {}
};

// Where the offline executor's input comes from, a block at a time (a file read as it goes:
// offline_input.hpp; signals in memory: PlanarSignal).
class BlockSource {
 public:
  virtual ~BlockSource() = default;
  virtual int channels() const = 0;
  virtual int64_t frames() const = 0;  // in all (for progress)
  // Writes the next frames (at most kBlockFrames) of every channel to planar[c]; returns how
  // many, 0 at the end. Only the last block may be short.
  virtual size_t read(std::span<float* const> planar) = 0;
};

// Planar channels in memory as a BlockSource.
class PlanarSignal : public BlockSource {
 public:
  explicit PlanarSignal(std::span<const std::vector<float>> channels) : channels_(channels) {}
  int channels() const override { return static_cast<int>(channels_.size()); }
  int64_t frames() const override { return channels_.empty() ? 0 : static_cast<int64_t>(channels_[0].size()); }
  size_t read(std::span<float* const> planar) override;

 private:
  std::span<const std::vector<float>> channels_;
  size_t at_ = 0;
};

class OfflineExecutor : public Clock, public MessageSink {
 public:
  using LogFn = std::function<void(const std::string&)>;
  explicit OfflineExecutor(Graph& graph, LogFn warn = {});
  ~OfflineExecutor() override;

  void set_observer(OfflineObserver* observer) { observer_ = observer; }
  // configure + activate every agent (throws ConfigError).
  void start(const ConfigureContext& base);
  // One block: `input` holds graph.input_channels planar channels of kBlockFrames each.
  void step(std::span<const float* const> input);
  // Runs a source to its end, block by block (the last block padded with zeros).
  void run(BlockSource& source, const std::function<void(double)>& progress = {});
  // The same for a whole planar multichannel signal in memory.
  void run(std::span<const std::vector<float>> channels, const std::function<void(double)>& progress = {});
  void stop();

  TimePoint now() const override { return now_; }
  void publish(int topic_index, const void* message) override;
  int64_t blocks_done() const { return block_index_; }

 private:
  void deliver_due(int64_t tick_start);
  void fire_timers(int64_t tick_start);
  void move_audio(AudioEdge& edge, std::span<const float* const> input);
  void report_warnings();

  Graph& graph_;
  LogFn warn_;
  OfflineObserver* observer_ = nullptr;
  TimePoint now_{};
  int64_t block_index_ = 0;
  AgentHost* current_ = nullptr;
  std::vector<std::vector<int64_t>> timer_next_due_;  // per agent, per timer
  std::vector<std::vector<int64_t>> timer_count_;
  std::vector<std::max_align_t> scratch_;  // one message taken off a queue for delivery
  bool started_ = false;
};

}  // namespace masa::rt
