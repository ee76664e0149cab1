#include "quality_worker.hpp"

#include <cmath>

namespace masa::agents::sqa {

void QualityWorker::start(QualityEstimator& estimator, int window_samples, int slots) {
  stop();
  estimator_ = &estimator;
  slots_.assign(static_cast<size_t>(slots < 1 ? 1 : slots), QualityJob{});
  for (auto& s : slots_) s.samples.assign(static_cast<size_t>(window_samples), 0.0f);
  submitted_.store(0);
  done_.store(0);
  collected_ = 0;
  stopping_.store(false);
  thread_ = std::thread([this] { run(); });
}

void QualityWorker::stop() {
  if (!thread_.joinable()) return;
  stopping_.store(true, std::memory_order_release);
  wake_.fetch_add(1, std::memory_order_release);
  wake_.notify_one();
  thread_.join();
}

QualityJob* QualityWorker::free_slot() {
  if (slots_.empty()) return nullptr;
  const uint32_t s = submitted_.load(std::memory_order_relaxed);
  if (s - collected_ >= slots_.size()) return nullptr;
  return &slots_[s % slots_.size()];
}

void QualityWorker::submit() {
  submitted_.fetch_add(1, std::memory_order_release);
  wake_.fetch_add(1, std::memory_order_release);
  wake_.notify_one();
}

void QualityWorker::wait_oldest() {
  uint32_t d = done_.load(std::memory_order_acquire);
  while (d == collected_) {
    done_.wait(d, std::memory_order_acquire);
    d = done_.load(std::memory_order_acquire);
  }
}

void QualityWorker::collect() { ++collected_; }

void QualityWorker::run() {
  uint32_t done = done_.load(std::memory_order_relaxed);
  for (;;) {
    const uint32_t w = wake_.load(std::memory_order_acquire);
    if (stopping_.load(std::memory_order_acquire)) return;
    if (submitted_.load(std::memory_order_acquire) == done) {
      wake_.wait(w, std::memory_order_acquire);
      continue;
    }
    QualityJob& job = slots_[done % slots_.size()];
    try {
      job.result = estimator_->estimate(job.samples);
      job.failed = !std::isfinite(job.result.stoi) || !std::isfinite(job.result.si_sdr_db);
    } catch (...) {
      job.failed = true;
    }
    done_.store(++done, std::memory_order_release);
    done_.notify_all();
  }
}

}  // namespace masa::agents::sqa
