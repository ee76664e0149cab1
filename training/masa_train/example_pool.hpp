#pragma once
// A deterministic, slowly refreshed pool of rendered examples. Rendering a scene costs about as
// much as a few training steps, so examples are reused: slot j starts with example j, and every
// `refresh_every` steps the oldest slot is replaced by the next new example. What the pool holds
// at step t depends only on (seed, t), so a resumed run sees the same data as an unbroken one.
// The next replacement is rendered ahead on a worker thread.
#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <vector>

#include "training_example.hpp"

namespace masa::training {

using ProviderFactory = std::function<sim::SignalProvider()>;

struct PoolOptions {
  size_t size = 128;
  int64_t refresh_every = 4;  // steps per replaced slot; 0 = never refresh
  uint64_t seed = 1;
  uint64_t stream = 1;  // separates the training, validation and evaluation seeds
  int threads = 2;      // for the initial fill
};

class ExamplePool {
 public:
  ExamplePool(ExampleOptions examples, PoolOptions pool, ProviderFactory providers);
  ~ExamplePool();
  // Brings the pool to its contents at `step` (renders what is missing; the first call fills it).
  void advance_to(int64_t step);
  size_t size() const { return slots_.size(); }
  const TrainingExample& operator[](size_t i) const { return slots_[i]; }
  // Examples rendered so far (initial fill included).
  int64_t rendered() const { return rendered_; }
  // The id slot j holds at step t, and the seed of example id.
  int64_t id_at(size_t slot, int64_t step) const;
  uint64_t seed_of(int64_t id) const;

 private:
  TrainingExample render(int64_t id, const sim::SignalProvider& provider) const;
  ExampleOptions examples_;
  PoolOptions pool_;
  ProviderFactory providers_;
  sim::SignalProvider worker_provider_;
  std::vector<TrainingExample> slots_;
  std::vector<int64_t> ids_;
  std::future<TrainingExample> next_;
  int64_t next_id_ = -1;
  int64_t rendered_ = 0;
};

// Calls work(i, provider) for every i in [0, count) on `threads` threads, each thread with its own
// signal provider (they are not thread-safe); the first exception stops the others and is rethrown.
void for_each_parallel(size_t count, int threads, const ProviderFactory& providers,
                       const std::function<void(size_t, const sim::SignalProvider&)>& work);

// Renders examples [0, count) of a stream with `threads` threads (validation and evaluation sets).
std::vector<TrainingExample> render_examples(const ExampleOptions& examples, uint64_t seed, uint64_t stream,
                                             size_t count, int threads, const ProviderFactory& providers);

}  // namespace masa::training
