#include "quality_estimator.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>

namespace masa::agents::sqa {
namespace {
std::map<std::string, EstimatorLoader>& loaders() {
  static std::map<std::string, EstimatorLoader> m;
  return m;
}
}  // namespace

bool register_quality_estimator(std::string architecture, EstimatorLoader loader) {
  loaders()[std::move(architecture)] = std::move(loader);
  return true;
}

std::vector<std::string> quality_estimator_architectures() {
  std::vector<std::string> v;
  for (const auto& [name, loader] : loaders()) v.push_back(name);
  return v;
}

std::unique_ptr<QualityEstimator> load_quality_estimator(const std::filesystem::path& path) {
  std::string known;
  for (const auto& a : quality_estimator_architectures()) known += (known.empty() ? "'" : ", '") + a + "'";
  if (!std::filesystem::exists(path)) {
    throw std::invalid_argument("quality model " + path.string() +
                                " does not exist. It needs a safetensors file of a quality estimator (architecture " +
                                known + "); train one (masa-train, see docs/models.md) or set model to its path.");
  }
  nn::SafeTensors st;
  try {
    st = nn::SafeTensors::load(path);
  } catch (const nn::WeightError& e) {
    throw std::invalid_argument(std::string("quality model: ") + e.what());
  }
  const auto& meta = st.metadata();
  const auto it = meta.find("architecture");
  if (it == meta.end()) {
    throw std::invalid_argument("quality model " + path.string() + ": no 'architecture' in its metadata; expected " + known);
  }
  const auto loader = loaders().find(it->second);
  if (loader == loaders().end()) {
    throw std::invalid_argument("quality model " + path.string() + ": architecture '" + it->second +
                                "' is not a quality estimator; expected " + known);
  }
  try {
    return loader->second(st);
  } catch (const std::exception& e) {
    throw std::invalid_argument("quality model " + path.string() + " (architecture '" + it->second + "'): " + e.what());
  }
}

}  // namespace masa::agents::sqa
