#pragma once
// What every training command shares: the output folder layout, checkpoints that survive a
// kill (written to a temporary folder, then renamed), progress lines and the JSON log.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

namespace masa::training {

struct RunBudget {
  int64_t steps = 1000;
  double time_limit_min = 0.0;  // 0 = none; the run stops at the first step past it
  // With a time limit: keep going past it while the best validation is younger than this many
  // minutes ("at least the time limit, or until validation has not improved for patience
  // minutes, whichever is later"). 0 = stop at the time limit.
  double patience_min = 0.0;

  bool out_of_time(double wall_s) const { return time_limit_min > 0 && wall_s >= time_limit_min * 60.0; }
  // out_of_time, extended by the patience: best_wall_s is the wall time of the best validation.
  bool should_stop(double wall_s, double best_wall_s) const {
    if (!out_of_time(wall_s)) return false;
    return patience_min <= 0 || wall_s - best_wall_s >= patience_min * 60.0;
  }
  // Seconds left: by the step rate of this segment (`done` steps in `segment_s`), capped by the
  // time limit.
  double eta_s(int64_t step, int64_t done, double segment_s, double wall_s) const;
};

// The rate is the run's choice, not the checkpoint's: a resumed run trains at --lr (a lower rate
// continues a run whose validation has plateaued), whatever the loaded optimiser state holds.
inline void set_learning_rate(torch::optim::Adam& optimizer, double lr) {
  for (auto& g : optimizer.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
}

// out/checkpoint/{model.pt, optimizer.pt, state.json}; out/log.jsonl; out/best.safetensors.
class TrainingRun {
 public:
  explicit TrainingRun(std::filesystem::path out);
  const std::filesystem::path& out() const { return out_; }
  std::filesystem::path checkpoint_dir() const { return out_ / "checkpoint"; }
  bool has_checkpoint() const;
  // Whether to continue the checkpoint in out(): throws std::invalid_argument (naming --resume)
  // when there is one and `resume` was not asked for, so nothing is overwritten by accident.
  bool resuming(bool resume) const;
  nlohmann::json read_state() const;
  // Model and optimiser beside state.json (torch's own format), replaced atomically.
  template <class Model, class Optimizer>
  void save_checkpoint(const nlohmann::json& state, Model& model, Optimizer& optimizer) {
    checkpoint(state, [&](const std::filesystem::path& d) {
      torch::save(model, (d / "model.pt").string());
      torch::save(optimizer, (d / "optimizer.pt").string());
    });
  }
  // Loads model and optimiser; returns state.json.
  template <class Model, class Optimizer>
  nlohmann::json load_checkpoint(Model& model, Optimizer& optimizer) const {
    torch::load(model, (checkpoint_dir() / "model.pt").string());
    torch::load(optimizer, (checkpoint_dir() / "optimizer.pt").string());
    return read_state();
  }
  // Writes the files `write(dir)` puts in dir, plus state.json, atomically replacing the old ones.
  template <class WriteFiles>
  void checkpoint(const nlohmann::json& state, WriteFiles write) {
    const auto tmp = out_ / "checkpoint.tmp";
    std::filesystem::remove_all(tmp);
    std::filesystem::create_directories(tmp);
    write(tmp);
    write_json(tmp / "state.json", state);
    const auto old = out_ / "checkpoint.old";
    std::filesystem::remove_all(old);
    if (std::filesystem::exists(checkpoint_dir())) std::filesystem::rename(checkpoint_dir(), old);
    std::filesystem::rename(tmp, checkpoint_dir());
    std::filesystem::remove_all(old);
  }
  void log(const nlohmann::json& line);
  static void write_json(const std::filesystem::path& path, const nlohmann::json& j);

 private:
  std::filesystem::path out_;
  std::ofstream log_;
};

// "1:02:03" for ETA lines.
std::string clock_text(double seconds);

// Seconds since construction, plus what earlier (resumed) segments of the run took.
class WallClock {
 public:
  explicit WallClock(double earlier_s = 0.0) : earlier_(earlier_s), start_(std::chrono::steady_clock::now()) {}
  double seconds() const {
    return earlier_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  double this_segment() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  double earlier_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace masa::training
