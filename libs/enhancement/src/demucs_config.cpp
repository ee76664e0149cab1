#include <cmath>
#include <sstream>
#include <stdexcept>

#include "masa/enhancement/demucs.hpp"

namespace masa::enhancement {

void DemucsConfig::validate() const {
  auto bad = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument("Demucs " + field + ": " + why);
  };
  if (chin < 1) bad("chin", "must be >= 1");
  if (chout < 1) bad("chout", "must be >= 1");
  if (hidden < 1) bad("hidden", "must be >= 1");
  if (depth < 1 || depth > 10) bad("depth", "must be in [1, 10]");
  if (kernel_size < 1) bad("kernel_size", "must be >= 1");
  if (stride < 1 || stride > kernel_size) bad("stride", "must be in [1, kernel_size]");
  if (resample != 1 && resample != 2 && resample != 4) bad("resample", "must be 1, 2 or 4");
  if (!(growth > 0.0)) bad("growth", "must be > 0");
  if (max_hidden < 1) bad("max_hidden", "must be >= 1");
  if (!(floor >= 0.0)) bad("floor", "must be >= 0");
  if (sample_rate < 1) bad("sample_rate", "must be >= 1");
  if (lstm_layers < 1) bad("lstm_layers", "must be >= 1");
}

std::vector<int> DemucsConfig::channels() const {
  std::vector<int> h;
  int c = hidden;
  for (int i = 0; i < depth; ++i) {
    h.push_back(c);
    c = std::min(static_cast<int>(growth * c), max_hidden);
  }
  return h;
}

int DemucsConfig::valid_length(int length) const {
  double n = std::ceil(static_cast<double>(length) * resample);
  for (int i = 0; i < depth; ++i) n = std::max(std::ceil((n - kernel_size) / stride) + 1.0, 1.0);
  for (int i = 0; i < depth; ++i) n = (n - 1.0) * stride + kernel_size;
  return static_cast<int>(std::ceil(n / resample));
}

int DemucsConfig::total_stride() const {
  int s = 1;
  for (int i = 0; i < depth; ++i) s *= stride;
  return s / resample;
}

namespace {
std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}
std::string flag(bool b) { return b ? "true" : "false"; }
}  // namespace

std::map<std::string, std::string> DemucsConfig::to_metadata() const {
  return {{"chin", std::to_string(chin)},
          {"chout", std::to_string(chout)},
          {"hidden", std::to_string(hidden)},
          {"depth", std::to_string(depth)},
          {"kernel_size", std::to_string(kernel_size)},
          {"stride", std::to_string(stride)},
          {"resample", std::to_string(resample)},
          {"growth", num(growth)},
          {"max_hidden", std::to_string(max_hidden)},
          {"causal", flag(causal)},
          {"normalize", flag(normalize)},
          {"glu", flag(glu)},
          {"rescale", num(rescale)},
          {"floor", num(floor)},
          {"sample_rate", std::to_string(sample_rate)},
          {"lstm_layers", std::to_string(lstm_layers)}};
}

DemucsConfig DemucsConfig::from_metadata(const nn::SafeTensors& st) {
  const std::string where = st.path().string() + ": metadata '";
  auto integer = [&](const char* key) { return st.meta_int(key); };
  auto real = [&](const char* key) { return st.meta_real(key); };
  auto boolean = [&](const char* key) {
    const std::string& v = st.meta(key);
    if (v == "true" || v == "1") return true;
    if (v == "false" || v == "0") return false;
    throw nn::WeightError(where + key + "' = '" + v + "' is not true/false");
  };
  DemucsConfig c;
  c.chin = integer("chin");
  c.chout = integer("chout");
  c.hidden = integer("hidden");
  c.depth = integer("depth");
  c.kernel_size = integer("kernel_size");
  c.stride = integer("stride");
  c.resample = integer("resample");
  c.growth = real("growth");
  c.max_hidden = integer("max_hidden");
  c.causal = boolean("causal");
  c.normalize = boolean("normalize");
  c.glu = boolean("glu");
  c.floor = real("floor");
  c.sample_rate = integer("sample_rate");
  c.lstm_layers = integer("lstm_layers");
  if (st.metadata().count("rescale")) c.rescale = real("rescale");
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    throw nn::WeightError(st.path().string() + ": " + e.what());
  }
  return c;
}

}  // namespace masa::enhancement
