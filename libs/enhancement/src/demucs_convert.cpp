#include "masa/enhancement/demucs_convert.hpp"

#include <stdexcept>

namespace masa::enhancement {

namespace {
const nn::Tensor& need(const nn::TorchCheckpoint& ck, const std::string& name) {
  auto it = ck.state.find(name);
  if (it == ck.state.end()) throw nn::WeightError("checkpoint: tensor '" + name + "' is missing");
  return it->second;
}

int kw_int(const std::map<std::string, std::string>& kw, const std::string& key, int fallback) {
  auto it = kw.find(key);
  if (it == kw.end()) return fallback;
  try {
    return std::stoi(it->second);
  } catch (const std::exception&) {
    throw nn::WeightError("checkpoint kwargs: '" + key + "' = '" + it->second + "' is not an integer");
  }
}
double kw_real(const std::map<std::string, std::string>& kw, const std::string& key, double fallback) {
  auto it = kw.find(key);
  if (it == kw.end()) return fallback;
  try {
    return std::stod(it->second);
  } catch (const std::exception&) {
    throw nn::WeightError("checkpoint kwargs: '" + key + "' = '" + it->second + "' is not a number");
  }
}
bool kw_bool(const std::map<std::string, std::string>& kw, const std::string& key, bool fallback) {
  auto it = kw.find(key);
  if (it == kw.end()) return fallback;
  if (it->second == "true" || it->second == "1") return true;
  if (it->second == "false" || it->second == "0") return false;
  throw nn::WeightError("checkpoint kwargs: '" + key + "' = '" + it->second + "' is not a bool");
}
}  // namespace

ConvertedModel convert_denoiser_checkpoint(const nn::TorchCheckpoint& ck, const ConvertOptions& opt) {
  ConvertedModel m;
  m.architecture = ck.state.count("encoder_int.0.0.weight") ? kArchDemucsMix : kArchDemucs;
  const std::string lstm_prefix = m.architecture == kArchDemucs ? "lstm.lstm." : "lstm_can.lstm.";
  // Shapes first: they define a bare state_dict and cross-check the kwargs of a package.
  const nn::Tensor& first = need(ck, "encoder.0.0.weight");
  if (first.shape.size() != 3) throw nn::WeightError("checkpoint: tensor 'encoder.0.0.weight' is not rank 3");
  DemucsConfig c;
  c.hidden = static_cast<int>(first.shape[0]);
  c.chin = static_cast<int>(first.shape[1]);
  c.kernel_size = static_cast<int>(first.shape[2]);
  c.depth = 0;
  std::vector<int> h;
  while (ck.state.count("encoder." + std::to_string(c.depth) + ".0.weight")) {
    h.push_back(static_cast<int>(ck.state.at("encoder." + std::to_string(c.depth) + ".0.weight").shape[0]));
    ++c.depth;
  }
  c.glu = need(ck, "encoder.0.2.weight").shape[0] == 2 * c.hidden;
  c.chout = static_cast<int>(need(ck, "decoder." + std::to_string(c.depth - 1) + ".2.weight").shape[1]);
  c.growth = h.size() > 1 ? static_cast<double>(h[1]) / h[0] : 2.0;
  c.max_hidden = 10000;
  for (size_t i = 1; i < h.size(); ++i) {
    if (h[i] < static_cast<int>(c.growth * h[i - 1])) c.max_hidden = h[i];
  }
  c.causal = !ck.state.count(lstm_prefix + "weight_ih_l0_reverse");
  c.lstm_layers = 0;
  while (ck.state.count(lstm_prefix + "weight_ih_l" + std::to_string(c.lstm_layers))) ++c.lstm_layers;
  c.stride = 4;
  c.resample = 4;
  // Package kwargs (best.th / checkpoint.th) override what shapes cannot tell.
  const auto& kw = ck.kwargs;
  c.chin = kw_int(kw, "chin", c.chin);
  c.chout = kw_int(kw, "chout", c.chout);
  c.hidden = kw_int(kw, "hidden", c.hidden);
  c.depth = kw_int(kw, "depth", c.depth);
  c.kernel_size = kw_int(kw, "kernel_size", c.kernel_size);
  c.stride = kw_int(kw, "stride", c.stride);
  c.resample = kw_int(kw, "resample", c.resample);
  c.growth = kw_real(kw, "growth", c.growth);
  c.max_hidden = kw_int(kw, "max_hidden", c.max_hidden);
  c.causal = kw_bool(kw, "causal", c.causal);
  c.normalize = kw_bool(kw, "normalize", c.normalize);
  c.glu = kw_bool(kw, "glu", c.glu);
  c.rescale = kw_real(kw, "rescale", c.rescale);
  c.floor = kw_real(kw, "floor", c.floor);
  c.sample_rate = kw_int(kw, "sample_rate", c.sample_rate);
  c.lstm_layers = kw_int(kw, "lstm_depth", c.lstm_layers);
  if (opt.stride) c.stride = *opt.stride;
  if (opt.resample) c.resample = *opt.resample;
  if (opt.sample_rate) c.sample_rate = *opt.sample_rate;
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    throw nn::WeightError(std::string("checkpoint: ") + e.what());
  }
  m.config = c;
  const auto shapes = demucs_expected_shapes(c, m.architecture);
  for (const auto& [name, shape] : shapes) {
    const nn::Tensor& t = need(ck, name);
    if (t.shape != shape) {
      throw nn::WeightError("checkpoint: tensor '" + name + "' has shape " + nn::shape_to_string(t.shape) +
                            ", expected " + nn::shape_to_string(shape));
    }
    m.tensors.emplace(name, t);
  }
  for (const auto& [name, t] : ck.state)
    if (!shapes.count(name)) m.ignored.push_back(name);
  m.metadata = c.to_metadata();
  m.metadata["architecture"] = m.architecture;
  m.metadata["source"] = opt.source;
  m.metadata["source_format"] = ck.format + " " + ck.layout;
  if (!ck.class_name.empty()) m.metadata["source_class"] = ck.class_name;
  m.metadata["converted_by"] = "masa convert-demucs";
  return m;
}

}  // namespace masa::enhancement
