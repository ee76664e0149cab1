#include "enhancer_evaluation.hpp"

#include <algorithm>
#include <array>
#include <map>
#include <stdexcept>

#include "masa/enhancement/demucs.hpp"
#include "masa/enhancement/lstm_mask.hpp"
#include "masa/metrics/si_sdr.hpp"
#include "masa/metrics/stoi.hpp"
#include "masa/nn/safetensors.hpp"

namespace masa::training {

namespace {

class BlockEnhancer {
 public:
  BlockEnhancer(const std::filesystem::path& path, int block) : block_(block) {
    const auto st = nn::SafeTensors::load(path);
    arch_ = st.meta("architecture");
    if (arch_ == enhancement::kArchDemucsMix) {
      mix_weights_ = enhancement::DemucsMixWeights::load(st);
      mix_.configure(mix_weights_, block);
    } else if (arch_ == enhancement::kArchDemucs) {
      weights_ = enhancement::DemucsWeights::load(st);
      mono_.configure(weights_, block);
    } else if (arch_ == enhancement::kArchLstmMask || arch_ == enhancement::kArchLstmMaskMix) {
      mask_weights_ = enhancement::LstmMaskWeights::load(st);
      mask_.configure(mask_weights_, block);
    } else {
      throw std::invalid_argument(path.string() + ": architecture '" + arch_ + "' is not an enhancer");
    }
  }
  bool mix() const { return arch_ == enhancement::kArchDemucsMix || arch_ == enhancement::kArchLstmMaskMix; }
  std::vector<float> run(const std::vector<float>& m, const std::vector<float>& q, float dry) {
    if (mix() && q.size() != m.size())
      throw std::invalid_argument(arch_ + " needs the interference beam of every example");
    if (arch_.rfind("lstmmask", 0) != 0) return run_demucs(m, q, dry);
    // Streaming: the signal, then latency() zeros to flush it, in chunks of block samples.
    mask_.reset();
    const auto lat = static_cast<size_t>(mask_weights_.config.latency());
    std::vector<float> mp(m), qp(mix() ? q : std::vector<float>{});
    mp.resize(m.size() + lat, 0.0f);
    if (mix()) qp.resize(mp.size(), 0.0f);
    std::vector<float> out(mp.size(), 0.0f);
    for (size_t at = 0; at < mp.size(); at += static_cast<size_t>(block_)) {
      const size_t n = std::min(static_cast<size_t>(block_), mp.size() - at);
      mask_.process(std::span<const float>(mp.data() + at, n),
                    mix() ? std::span<const float>(qp.data() + at, n) : std::span<const float>(),
                    std::span<float>(out.data() + at, n), dry);
    }
    out.erase(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(lat));
    return out;
  }

 private:
  std::vector<float> run_demucs(const std::vector<float>& m, const std::vector<float>& q, float dry) {
    std::vector<float> out(m.size(), 0.0f);
    for (size_t at = 0; at < m.size(); at += static_cast<size_t>(block_)) {
      const size_t n = std::min(static_cast<size_t>(block_), m.size() - at);
      std::span<const float> in(m.data() + at, n);
      std::span<float> y(out.data() + at, n);
      if (mix()) mix_.process(in, std::span<const float>(q.data() + at, n), y, {});
      else mono_.process(in, y);
    }
    for (size_t i = 0; i < out.size(); ++i) out[i] = dry * m[i] + (1.0f - dry) * out[i];
    return out;
  }

  int block_;
  std::string arch_;
  enhancement::DemucsWeights weights_;
  enhancement::DemucsMixWeights mix_weights_;
  enhancement::Demucs mono_;
  enhancement::DemucsMix mix_;
  enhancement::LstmMaskWeights mask_weights_;
  enhancement::LstmMask mask_;
};

}  // namespace

std::vector<float> enhance_blocks(const std::filesystem::path& model, const std::vector<float>& target,
                                  const std::vector<float>& interference, int block, float dry) {
  BlockEnhancer e(model, block);
  return e.run(target, interference, dry);
}

nlohmann::json evaluate_enhancer(const EnhancerEvaluationOptions& o, const std::vector<TrainingExample>& set) {
  if (set.empty()) throw std::invalid_argument("no examples to evaluate on");
  BlockEnhancer e(o.model, o.block);
  nlohmann::json rows = nlohmann::json::array();
  double s_in = 0, s_out = 0, t_in = 0, t_out = 0;
  // Sums by kind: "speech0", "speech1", "speech2" (speech interferers), "urban" (any urban sound).
  std::map<std::string, std::array<double, 5>> kinds;
  for (const auto& ex : set) {
    const auto y = e.run(ex.target_beam, ex.interference_beam, o.dry);
    const double si_in = metrics::si_sdr(ex.clean, ex.target_beam), si_out = metrics::si_sdr(ex.clean, y);
    const double st_in = metrics::stoi(ex.clean, ex.target_beam, kModelRate), st_out = metrics::stoi(ex.clean, y, kModelRate);
    rows.push_back({{"seed", ex.seed},
                    {"voice", ex.voice},
                    {"array", ex.array},
                    {"speech_interferers", ex.speech_interferers},
                    {"urban", ex.urban},
                    {"si_sdr_in_db", si_in},
                    {"si_sdr_out_db", si_out},
                    {"stoi_in", st_in},
                    {"stoi_out", st_out}});
    s_in += si_in;
    s_out += si_out;
    t_in += st_in;
    t_out += st_out;
    auto add = [&](const std::string& kind) {
      auto& k = kinds[kind];
      k[0] += 1;
      k[1] += si_in;
      k[2] += si_out;
      k[3] += st_in;
      k[4] += st_out;
    };
    add("speech" + std::to_string(ex.speech_interferers));
    if (ex.urban) add("urban");
  }
  nlohmann::json by_kind = nlohmann::json::object();
  for (const auto& [kind, k] : kinds) {
    by_kind[kind] = {{"examples", k[0]},
                     {"si_sdr_in_db", k[1] / k[0]},
                     {"si_sdr_out_db", k[2] / k[0]},
                     {"si_sdr_gain_db", (k[2] - k[1]) / k[0]},
                     {"stoi_in", k[3] / k[0]},
                     {"stoi_out", k[4] / k[0]},
                     {"stoi_gain", (k[4] - k[3]) / k[0]}};
  }
  const auto k = static_cast<double>(set.size());
  nlohmann::json mean = {{"examples", set.size()},
                         {"si_sdr_in_db", s_in / k},
                         {"si_sdr_out_db", s_out / k},
                         {"si_sdr_gain_db", (s_out - s_in) / k},
                         {"stoi_in", t_in / k},
                         {"stoi_out", t_out / k},
                         {"stoi_gain", (t_out - t_in) / k}};
  return {{"model", o.model.string()}, {"block", o.block}, {"dry", o.dry},   {"mean", mean},
          {"by_kind", by_kind},          {"examples", rows}};
}

}  // namespace masa::training
