#include "training_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace masa::training {

TrainingRun::TrainingRun(std::filesystem::path out) : out_(std::move(out)) {
  std::filesystem::create_directories(out_);
  log_.open(out_ / "log.jsonl", std::ios::app);
  if (!log_) throw std::runtime_error((out_ / "log.jsonl").string() + ": cannot write");
}

bool TrainingRun::has_checkpoint() const { return std::filesystem::exists(checkpoint_dir() / "state.json"); }

bool TrainingRun::resuming(bool resume) const {
  if (!has_checkpoint()) return false;
  if (!resume)
    throw std::invalid_argument(out_.string() + " already holds a checkpoint: pass --resume to continue it, "
                                "or choose another --out");
  return true;
}

nlohmann::json TrainingRun::read_state() const {
  std::ifstream in(checkpoint_dir() / "state.json");
  if (!in) throw std::runtime_error((checkpoint_dir() / "state.json").string() + ": cannot read");
  return nlohmann::json::parse(in);
}

void TrainingRun::log(const nlohmann::json& line) {
  log_ << line.dump() << '\n';
  log_.flush();
}

void TrainingRun::write_json(const std::filesystem::path& path, const nlohmann::json& j) {
  const auto tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f) throw std::runtime_error(tmp + ": cannot write");
    f << j.dump(2) << '\n';
    if (!f) throw std::runtime_error(tmp + ": write failed");
  }
  std::filesystem::rename(tmp, path);
}

double RunBudget::eta_s(int64_t step, int64_t done, double segment_s, double wall_s) const {
  double eta = done > 0 ? static_cast<double>(steps - step) * segment_s / static_cast<double>(done) : INFINITY;
  if (time_limit_min > 0) eta = std::min(eta, time_limit_min * 60.0 - wall_s);
  return eta;
}

std::string clock_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const auto s = static_cast<long>(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

}  // namespace masa::training
