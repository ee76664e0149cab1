#include "enhancer_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <array>
#include <map>
#include <stdexcept>

#include "masa/dsp/real_fft.hpp"
#include "masa/enhancement/demucs.hpp"
#include "masa/enhancement/demucs_stream.hpp"
#include "masa/enhancement/lstm_mask.hpp"
#include "masa/metrics/si_sdr.hpp"
#include "masa/metrics/stoi.hpp"
#include "masa/nn/safetensors.hpp"

namespace masa::training {

namespace {

class BlockEnhancer {
 public:
  BlockEnhancer(const std::filesystem::path& path, int block, bool streaming) : block_(block), streaming_(streaming) {
    const auto st = nn::SafeTensors::load(path);
    arch_ = st.meta("architecture");
    if (arch_ == enhancement::kArchDemucsMix) {
      mix_weights_ = enhancement::DemucsMixWeights::load(st);
      if (streaming) mix_stream_.configure(mix_weights_, block);
      else mix_.configure(mix_weights_, block);
    } else if (arch_ == enhancement::kArchDemucs) {
      weights_ = enhancement::DemucsWeights::load(st);
      if (streaming) stream_.configure(weights_, block);
      else mono_.configure(weights_, block);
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
    if (arch_.rfind("lstmmask", 0) != 0) return streaming_ ? stream_demucs(m, q, dry) : run_demucs(m, q, dry);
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
  // As the agents stream: the signal, then latency() zeros to flush it, in chunks of block samples.
  std::vector<float> stream_demucs(const std::vector<float>& m, const std::vector<float>& q, float dry) {
    const bool two = mix();
    if (two) mix_stream_.reset();
    else stream_.reset();
    const auto lat = static_cast<size_t>(two ? mix_stream_.latency() : stream_.latency());
    std::vector<float> mp(m), qp(two ? q : std::vector<float>{});
    mp.resize(m.size() + lat, 0.0f);
    if (two) qp.resize(mp.size(), 0.0f);
    std::vector<float> out(mp.size(), 0.0f);
    for (size_t at = 0; at < mp.size(); at += static_cast<size_t>(block_)) {
      const size_t n = std::min(static_cast<size_t>(block_), mp.size() - at);
      std::span<float> y(out.data() + at, n);
      if (two) mix_stream_.process({mp.data() + at, n}, {qp.data() + at, n}, y, dry);
      else stream_.process({mp.data() + at, n}, y, dry);
    }
    out.erase(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(lat));
    return out;
  }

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
  bool streaming_;
  std::string arch_;
  enhancement::DemucsWeights weights_;
  enhancement::DemucsMixWeights mix_weights_;
  enhancement::Demucs mono_;
  enhancement::DemucsMix mix_;
  enhancement::DemucsStream stream_;
  enhancement::DemucsMixStream mix_stream_;
  enhancement::LstmMaskWeights mask_weights_;
  enhancement::LstmMask mask_;
};

}  // namespace

std::vector<float> enhance_blocks(const std::filesystem::path& model, const std::vector<float>& target,
                                  const std::vector<float>& interference, int block, float dry, bool streaming) {
  BlockEnhancer e(model, block, streaming);
  return e.run(target, interference, dry);
}

namespace {

// y = iSTFT(min(|C| / |B|, max_gain) · B) with the LstmMask's frames, aligned with b.
std::vector<float> oracle_gain(const std::vector<float>& b, const std::vector<float>& c, double max_gain) {
  constexpr size_t n = 512, hop = 256;
  dsp::RealFft fft(n);
  std::vector<float> w(n);
  for (size_t i = 0; i < n; ++i) w[i] = static_cast<float>(std::sqrt(0.5 - 0.5 * std::cos(2.0 * M_PI * static_cast<double>(i) / n)));
  const size_t len = b.size();
  std::vector<float> bp(hop + len + n, 0.0f), cp(bp.size(), 0.0f), y(bp.size(), 0.0f);
  std::copy(b.begin(), b.end(), bp.begin() + hop);
  std::copy(c.begin(), c.end(), cp.begin() + hop);
  std::vector<std::complex<float>> B(fft.bins());
  for (size_t at = 0; at + n <= bp.size(); at += hop) {
    for (size_t i = 0; i < n; ++i) fft.time()[i] = bp[at + i] * w[i];
    fft.forward();
    std::copy_n(fft.freq(), fft.bins(), B.begin());
    for (size_t i = 0; i < n; ++i) fft.time()[i] = cp[at + i] * w[i];
    fft.forward();
    for (size_t k = 0; k < fft.bins(); ++k) {
      const float mb = std::abs(B[k]), mc = std::abs(fft.freq()[k]);
      const float g = mb > 0 ? std::min(static_cast<float>(max_gain), mc / mb) : 0.0f;
      fft.freq()[k] = g * B[k];
    }
    fft.inverse();
    for (size_t i = 0; i < n; ++i) y[at + i] += fft.time()[i] * w[i] / static_cast<float>(n);
  }
  return {y.begin() + static_cast<std::ptrdiff_t>(hop), y.begin() + static_cast<std::ptrdiff_t>(hop + len)};
}

// Rows and means (overall, by kind) of `enhance` over the set.
nlohmann::json score_examples(const std::vector<TrainingExample>& set,
                              const std::function<std::vector<float>(const TrainingExample&)>& enhance);

}  // namespace

nlohmann::json evaluate_oracle_gain(const std::vector<TrainingExample>& set, double max_gain) {
  if (set.empty()) throw std::invalid_argument("no examples to evaluate on");
  auto r = score_examples(set, [&](const TrainingExample& ex) { return oracle_gain(ex.target_beam, ex.clean, max_gain); });
  r["model"] = "oracle gain <= " + std::to_string(max_gain);
  return r;
}

nlohmann::json evaluate_reference_mic(const std::vector<TrainingExample>& set) {
  if (set.empty()) throw std::invalid_argument("no examples to evaluate on");
  auto r = score_examples(set, [](const TrainingExample& ex) { return ex.reference_mic; });
  r["model"] = "mic 0, unprocessed";
  return r;
}

nlohmann::json evaluate_enhancer(const EnhancerEvaluationOptions& o, const std::vector<TrainingExample>& set) {
  if (set.empty()) throw std::invalid_argument("no examples to evaluate on");
  BlockEnhancer e(o.model, o.block, o.streaming);
  auto r = score_examples(set, [&](const TrainingExample& ex) { return e.run(ex.target_beam, ex.interference_beam, o.dry); });
  r["model"] = o.model.string();
  r["block"] = o.block;
  r["dry"] = o.dry;
  r["streaming"] = o.streaming;
  return r;
}

namespace {

nlohmann::json score_examples(const std::vector<TrainingExample>& set,
                              const std::function<std::vector<float>(const TrainingExample&)>& enhance) {
  nlohmann::json rows = nlohmann::json::array();
  double s_in = 0, s_out = 0, t_in = 0, t_out = 0;
  // Sums by kind: "speech0", "speech1", "speech2" (speech interferers), "urban" (any urban sound).
  std::map<std::string, std::array<double, 5>> kinds;
  for (const auto& ex : set) {
    const auto y = enhance(ex);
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
  return {{"mean", mean}, {"by_kind", by_kind}, {"examples", rows}};
}

}  // namespace

}  // namespace masa::training
