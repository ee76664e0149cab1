#include "example_pool.hpp"

#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

namespace masa::training {

void for_each_parallel(size_t count, int threads, const ProviderFactory& providers,
                       const std::function<void(size_t, const sim::SignalProvider&)>& work) {
  std::atomic<size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto run = [&] {
    const sim::SignalProvider provider = providers();
    for (size_t i = next++; i < count; i = next++) {
      try {
        work(i, provider);
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = count;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::max(1, threads); ++t) pool.emplace_back(run);
  run();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

namespace {

std::vector<TrainingExample> render_parallel(const ExampleOptions& examples, const std::vector<uint64_t>& seeds,
                                             int threads, const ProviderFactory& providers) {
  std::vector<TrainingExample> out(seeds.size());
  for_each_parallel(seeds.size(), threads, providers, [&](size_t i, const sim::SignalProvider& provider) {
    out[i] = make_training_example(examples, seeds[i], provider);
  });
  return out;
}

}  // namespace

std::vector<TrainingExample> render_examples(const ExampleOptions& examples, uint64_t seed, uint64_t stream,
                                             size_t count, int threads, const ProviderFactory& providers) {
  std::vector<uint64_t> seeds(count);
  for (size_t i = 0; i < count; ++i) seeds[i] = derive_seed(seed, stream, i);
  return render_parallel(examples, seeds, threads, providers);
}

ExamplePool::ExamplePool(ExampleOptions examples, PoolOptions pool, ProviderFactory providers)
    : examples_(std::move(examples)), pool_(pool), providers_(std::move(providers)) {
  if (pool_.size == 0) throw std::invalid_argument("the example pool needs at least one slot");
  worker_provider_ = providers_();
}

ExamplePool::~ExamplePool() {
  if (next_.valid()) next_.wait();
}

uint64_t ExamplePool::seed_of(int64_t id) const {
  return derive_seed(pool_.seed, pool_.stream, static_cast<uint64_t>(id));
}

int64_t ExamplePool::id_at(size_t slot, int64_t step) const {
  const auto P = static_cast<int64_t>(pool_.size);
  const int64_t replaced = pool_.refresh_every > 0 ? step / pool_.refresh_every : 0;
  const auto j = static_cast<int64_t>(slot);
  // The newest id ≡ j (mod P) below P + replaced.
  return j + P * ((P + replaced - 1 - j) / P);
}

TrainingExample ExamplePool::render(int64_t id, const sim::SignalProvider& provider) const {
  return make_training_example(examples_, seed_of(id), provider);
}

void ExamplePool::advance_to(int64_t step) {
  if (slots_.empty()) {
    // First fill: every slot's id at this step, rendered in parallel.
    std::vector<int64_t> wanted(pool_.size);
    std::vector<uint64_t> seeds(pool_.size);
    for (size_t j = 0; j < pool_.size; ++j) {
      wanted[j] = id_at(j, step);
      seeds[j] = seed_of(wanted[j]);
    }
    slots_ = render_parallel(examples_, seeds, pool_.threads, providers_);
    ids_ = wanted;
    rendered_ += static_cast<int64_t>(pool_.size);
  }
  for (size_t j = 0; j < pool_.size; ++j) {
    const int64_t id = id_at(j, step);
    if (id == ids_[j]) continue;
    if (next_.valid() && next_id_ == id) {
      slots_[j] = next_.get();
    } else {
      if (next_.valid()) next_.get();
      slots_[j] = render(id, worker_provider_);
    }
    ids_[j] = id;
    ++rendered_;
    if (pool_.refresh_every > 0) {
      // Start on the replacement after this one, off the training thread.
      next_id_ = id + 1;
      next_ = std::async(std::launch::async, [this, nid = next_id_] { return render(nid, worker_provider_); });
    }
  }
}

}  // namespace masa::training
