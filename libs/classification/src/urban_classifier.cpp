#include "masa/classification/urban_classifier.hpp"

#include <libsvm/svm.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <unistd.h>

#include "libsvm_model_check.hpp"

namespace {
// libsvm reads and writes model files through static buffers (svm.cpp's `line` and
// `max_line_len`): two loads at once on different threads corrupt the heap. Every model file
// of the process goes through this lock.
std::mutex& libsvm_file_mutex() {
  static std::mutex m;
  return m;
}
}  // namespace

namespace masa::classification {
namespace fs = std::filesystem;
using nlohmann::json;

// ---- features ---------------------------------------------------------------------------------

void validate(const FeatureParams& p) {
  validate(p.mfcc);
  if (p.window_samples < p.mfcc.n_fft) throw std::invalid_argument("feature parameters: window_samples must be >= n_fft");
  if (!(p.fade_s >= 0) || p.fade_s * p.mfcc.sample_rate * 2 > p.window_samples)
    throw std::invalid_argument("feature parameters: fade_s must be >= 0 and both fades must fit in the window");
}

void WindowToFeatures::configure(const FeatureParams& p) {
  validate(p);
  p_ = p;
  mfcc_.configure(p.mfcc, static_cast<size_t>(p.window_samples));
  const size_t n = static_cast<size_t>(std::llround(p.fade_s * p.mfcc.sample_rate));
  fade_.resize(n);
  for (size_t i = 0; i < n; ++i) fade_[i] = static_cast<float>(static_cast<double>(i) / static_cast<double>(n));
  faded_.assign(static_cast<size_t>(p.window_samples), 0.0f);
}

void WindowToFeatures::compute(std::span<const float> window, std::span<float> out) {
  if (window.size() != faded_.size()) throw std::invalid_argument("features: window length differs from configure()");
  std::copy(window.begin(), window.end(), faded_.begin());
  const size_t n = fade_.size(), len = faded_.size();
  for (size_t i = 0; i < n; ++i) {
    faded_[i] *= fade_[i];
    faded_[len - 1 - i] *= fade_[i];
  }
  if (out.size() != feature_count()) throw std::invalid_argument("features: output length differs from feature_count()");
  const size_t frames = mfcc_.frames(), flat = mfcc_.feature_count();
  mfcc_.compute(faded_, out.first(flat));
  if (!p_.summary) return;
  for (size_t c = 0; c < static_cast<size_t>(p_.mfcc.n_mfcc); ++c) {
    const float* x = out.data() + c * frames;  // coefficient-major: out[c * frames + t]
    double sum = 0, sq = 0;
    float peak = x[0];
    for (size_t t = 0; t < frames; ++t) {
      sum += x[t];
      sq += static_cast<double>(x[t]) * x[t];
      peak = std::max(peak, x[t]);
    }
    const double mean = sum / static_cast<double>(frames);
    float* o = out.data() + flat + 3 * c;
    o[0] = static_cast<float>(mean);
    o[1] = static_cast<float>(std::sqrt(std::max(0.0, sq / static_cast<double>(frames) - mean * mean)));
    o[2] = peak;
  }
}

double rms(std::span<const float> x) {
  if (x.empty()) return 0.0;
  double s = 0.0;
  for (float v : x) s += static_cast<double>(v) * v;
  return std::sqrt(s / static_cast<double>(x.size()));
}

// ---- classifier -------------------------------------------------------------------------------

void UrbanClassifier::Deleter::operator()(svm_model* m) const {
  if (m) svm_free_and_destroy_model(&m);
}

UrbanClassifier::UrbanClassifier() = default;
UrbanClassifier::~UrbanClassifier() = default;
UrbanClassifier::UrbanClassifier(UrbanClassifier&&) noexcept = default;
UrbanClassifier& UrbanClassifier::operator=(UrbanClassifier&&) noexcept = default;

fs::path UrbanClassifier::features_file_for(const fs::path& model_file) {
  fs::path p = model_file;
  if (p.extension() == ".model") p.replace_extension();
  p += ".features.json";
  return p;
}

namespace {
void quiet(const char*) {}

json mfcc_to_json(const MfccParams& p) {
  return {{"sample_rate", p.sample_rate}, {"n_fft", p.n_fft}, {"hop", p.hop},     {"n_mels", p.n_mels},
          {"n_mfcc", p.n_mfcc},           {"fmin", p.fmin},   {"fmax", p.fmax},   {"top_db", p.top_db}};
}
}  // namespace

UrbanClassifier UrbanClassifier::load(const fs::path& model_file) {
  const fs::path side = features_file_for(model_file);
  auto fail = [](const fs::path& f, const std::string& what) { return ModelError(f.string() + ": " + what); };
  std::error_code ec;
  if (!fs::is_regular_file(model_file, ec)) throw fail(model_file, "model file not found (train one with `masa train-urban`)");
  if (!fs::is_regular_file(side, ec)) throw fail(side, "the model's feature/scaling file is missing (written by `masa train-urban` next to the model)");

  UrbanClassifier c;
  json j;
  {
    std::ifstream in(side);
    if (!in) throw fail(side, "cannot be read");
    try {
      in >> j;
    } catch (const std::exception& e) {
      throw fail(side, std::string("not valid JSON: ") + e.what());
    }
  }
  try {
    if (j.value("format", std::string()) != "masa-urban-svm-1") throw fail(side, "'format' must be \"masa-urban-svm-1\"");
    const json& f = j.at("features");
    const json& m = f.at("mfcc");
    MfccParams mp;
    mp.sample_rate = m.at("sample_rate").get<int>();
    mp.n_fft = m.at("n_fft").get<int>();
    mp.hop = m.at("hop").get<int>();
    mp.n_mels = m.at("n_mels").get<int>();
    mp.n_mfcc = m.at("n_mfcc").get<int>();
    mp.fmin = m.at("fmin").get<double>();
    mp.fmax = m.at("fmax").get<double>();
    mp.top_db = m.at("top_db").get<double>();
    c.fp_.mfcc = mp;
    c.fp_.window_samples = f.at("window_samples").get<int>();
    c.fp_.fade_s = f.at("fade_s").get<double>();
    c.fp_.summary = f.value("summary", false);  // models before the summary features have none
    c.classes_ = j.at("classes").get<std::vector<std::string>>();
    c.mean_ = j.at("scaling").at("mean").get<std::vector<double>>();
    std::vector<double> scale = j.at("scaling").at("scale").get<std::vector<double>>();
    if (scale.size() != c.mean_.size()) throw fail(side, "scaling.mean and scaling.scale differ in length");
    c.inv_scale_.resize(scale.size());
    for (size_t i = 0; i < scale.size(); ++i) {
      if (!(scale[i] > 0) || !std::isfinite(scale[i]) || !std::isfinite(c.mean_[i]))
        throw fail(side, "scaling entry " + std::to_string(i) + " is not a finite positive scale");
      c.inv_scale_[i] = 1.0 / scale[i];
    }
  } catch (const ModelError&) {
    throw;
  } catch (const std::exception& e) {
    throw fail(side, std::string("missing or mistyped field: ") + e.what());
  }
  try {
    validate(c.fp_);
  } catch (const std::invalid_argument& e) {
    throw fail(side, e.what());
  }
  if (c.classes_.size() < 2) throw fail(side, "needs at least two classes");
  {
    WindowToFeatures probe;
    probe.configure(c.fp_);
    if (probe.feature_count() != c.mean_.size())
      throw fail(side, "the feature parameters give " + std::to_string(probe.feature_count()) + " features but the scaling has " +
                           std::to_string(c.mean_.size()));
  }

  detail::check_libsvm_model_file(model_file);  // libsvm itself crashes on a truncated file
  svm_set_print_string_function(&quiet);
  {
    const std::lock_guard<std::mutex> lock(libsvm_file_mutex());
    c.model_.reset(svm_load_model(model_file.string().c_str()));
  }
  if (!c.model_) throw fail(model_file, "not a readable libsvm model");
  c.build_dense(model_file.string());
  c.cost_ = j.contains("svm") ? j["svm"].value("C", 0.0) : 0.0;
  return c;
}

void UrbanClassifier::build_dense(const std::string& where) {
  const svm_model* m = model_.get();
  auto fail = [&](const std::string& what) { return ModelError(where + ": " + what); };
  if (m->param.svm_type != C_SVC) throw fail("expected a C-SVC model (svm_type c_svc)");
  if (m->param.kernel_type != RBF) throw fail("expected an RBF kernel (kernel_type rbf)");
  if (m->nr_class < 2 || m->nr_class > static_cast<int>(classes_.size()))
    throw fail("has " + std::to_string(m->nr_class) + " classes; the feature file names " + std::to_string(classes_.size()));
  if (!m->label || !m->nSV || m->l <= 0) throw fail("lacks labels, per-class counts or support vectors");
  nr_class_ = m->nr_class;
  gamma_ = m->param.gamma;
  if (!(gamma_ > 0) || !std::isfinite(gamma_)) throw fail("gamma must be positive");
  label_.assign(m->label, m->label + nr_class_);
  count_.assign(m->nSV, m->nSV + nr_class_);
  start_.assign(static_cast<size_t>(nr_class_), 0);
  long total = 0;
  for (int i = 0; i < nr_class_; ++i) {
    if (label_[static_cast<size_t>(i)] < 0 || label_[static_cast<size_t>(i)] >= static_cast<int>(classes_.size()))
      throw fail("label " + std::to_string(label_[static_cast<size_t>(i)]) + " is not a class index of the feature file");
    if (count_[static_cast<size_t>(i)] < 0) throw fail("negative support-vector count");
    start_[static_cast<size_t>(i)] = static_cast<int>(total);
    total += count_[static_cast<size_t>(i)];
  }
  if (total != m->l) throw fail("per-class support-vector counts do not add up to the total");
  sv_rows_ = m->l;
  const size_t d = mean_.size();
  sv_.assign(static_cast<size_t>(sv_rows_) * d, 0.0);
  sv_norm2_.assign(static_cast<size_t>(sv_rows_), 0.0);
  for (long i = 0; i < sv_rows_; ++i) {
    double* row = sv_.data() + static_cast<size_t>(i) * d;
    for (const svm_node* n = m->SV[i]; n->index != -1; ++n) {
      if (n->index < 1 || static_cast<size_t>(n->index) > d)
        throw fail("support vector " + std::to_string(i) + " has feature index " + std::to_string(n->index) + " outside 1.." +
                   std::to_string(d));
      row[n->index - 1] = n->value;
    }
    double s = 0.0;
    for (size_t k = 0; k < d; ++k) s += row[k] * row[k];
    sv_norm2_[static_cast<size_t>(i)] = s;
  }
  coef_.assign(static_cast<size_t>(nr_class_ - 1) * static_cast<size_t>(sv_rows_), 0.0);
  for (int k = 0; k < nr_class_ - 1; ++k)
    for (long i = 0; i < sv_rows_; ++i) coef_[static_cast<size_t>(k) * static_cast<size_t>(sv_rows_) + static_cast<size_t>(i)] = m->sv_coef[k][i];
  const size_t pairs = static_cast<size_t>(nr_class_ * (nr_class_ - 1) / 2);
  rho_.assign(m->rho, m->rho + pairs);
  x_.assign(d, 0.0);
  kvalue_.assign(static_cast<size_t>(sv_rows_), 0.0);
  score_.assign(static_cast<size_t>(nr_class_), 0.0);
  vote_.assign(static_cast<size_t>(nr_class_), 0);
}

int UrbanClassifier::predict(std::span<const float> features, std::span<float> scores) {
  const size_t d = mean_.size();
  double xx = 0.0;
  for (size_t k = 0; k < d; ++k) {
    x_[k] = (static_cast<double>(features[k]) - mean_[k]) * inv_scale_[k];
    xx += x_[k] * x_[k];
  }
  // ||x - sv||^2 = ||x||^2 + ||sv||^2 - 2 x.sv; the dot products are one matrix-vector product
  // into preallocated storage (no temporary).
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Eigen::Map<const RowMajor> S(sv_.data(), sv_rows_, static_cast<Eigen::Index>(d));
  Eigen::Map<const Eigen::VectorXd> xv(x_.data(), static_cast<Eigen::Index>(d));
  Eigen::Map<Eigen::VectorXd> kv(kvalue_.data(), sv_rows_);
  kv.noalias() = S * xv;
  for (long i = 0; i < sv_rows_; ++i) {
    const double dist = xx + sv_norm2_[static_cast<size_t>(i)] - 2.0 * kvalue_[static_cast<size_t>(i)];
    kvalue_[static_cast<size_t>(i)] = std::exp(-gamma_ * std::max(0.0, dist));
  }
  std::fill(vote_.begin(), vote_.end(), 0);
  std::fill(score_.begin(), score_.end(), 0.0);
  size_t p = 0;
  const size_t L = static_cast<size_t>(sv_rows_);
  for (int i = 0; i < nr_class_; ++i)
    for (int j = i + 1; j < nr_class_; ++j) {
      const size_t si = static_cast<size_t>(start_[static_cast<size_t>(i)]), sj = static_cast<size_t>(start_[static_cast<size_t>(j)]);
      const double* c1 = coef_.data() + static_cast<size_t>(j - 1) * L;
      const double* c2 = coef_.data() + static_cast<size_t>(i) * L;
      double s = 0.0;
      for (int k = 0; k < count_[static_cast<size_t>(i)]; ++k) s += c1[si + static_cast<size_t>(k)] * kvalue_[si + static_cast<size_t>(k)];
      for (int k = 0; k < count_[static_cast<size_t>(j)]; ++k) s += c2[sj + static_cast<size_t>(k)] * kvalue_[sj + static_cast<size_t>(k)];
      s -= rho_[p++];
      if (s > 0)
        ++vote_[static_cast<size_t>(i)];
      else
        ++vote_[static_cast<size_t>(j)];
      score_[static_cast<size_t>(i)] += s;
      score_[static_cast<size_t>(j)] -= s;
    }
  int best = 0;
  for (int i = 1; i < nr_class_; ++i)
    if (vote_[static_cast<size_t>(i)] > vote_[static_cast<size_t>(best)]) best = i;
  for (size_t c = 0; c < scores.size(); ++c) scores[c] = 0.0f;
  for (int i = 0; i < nr_class_; ++i) {
    const size_t cls = static_cast<size_t>(label_[static_cast<size_t>(i)]);
    if (cls < scores.size()) scores[cls] = static_cast<float>(score_[static_cast<size_t>(i)] / (nr_class_ - 1));
  }
  return label_[static_cast<size_t>(best)];
}

int UrbanClassifier::predict_with_libsvm(std::span<const float> features) const {
  std::vector<svm_node> x(mean_.size() + 1);
  for (size_t k = 0; k < mean_.size(); ++k) x[k] = {static_cast<int>(k + 1), (static_cast<double>(features[k]) - mean_[k]) * inv_scale_[k]};
  x.back() = {-1, 0.0};
  return static_cast<int>(svm_predict(model_.get(), x.data()));
}

void UrbanClassifier::save(const fs::path& model_file) const {
  if (!model_) throw ModelError("save: no model");
  const fs::path side = features_file_for(model_file);
  int saved = 0;
  {
    const std::lock_guard<std::mutex> lock(libsvm_file_mutex());
    saved = svm_save_model(model_file.string().c_str(), model_.get());
  }
  if (saved != 0) throw ModelError(model_file.string() + ": cannot be written");
  std::vector<double> scale(inv_scale_.size());
  for (size_t i = 0; i < scale.size(); ++i) scale[i] = 1.0 / inv_scale_[i];
  json j = {{"format", "masa-urban-svm-1"},
            {"classes", classes_},
            {"features", {{"window_samples", fp_.window_samples}, {"fade_s", fp_.fade_s}, {"summary", fp_.summary}, {"mfcc", mfcc_to_json(fp_.mfcc)}}},
            {"svm", {{"C", cost_}, {"gamma", gamma_}}},  // C is not in libsvm's file (a training-only parameter)
            {"scaling", {{"mean", mean_}, {"scale", scale}}}};
  std::ofstream out(side);
  out << j.dump(1) << "\n";
  if (!out) throw ModelError(side.string() + ": cannot be written");
}

UrbanClassifier UrbanClassifier::train(const std::vector<std::vector<float>>& features, const std::vector<int>& labels,
                                       const std::vector<std::string>& classes, const FeatureParams& fp,
                                       const SvmTrainParams& sp) {
  if (features.empty() || features.size() != labels.size()) throw std::invalid_argument("train: need as many labels as feature rows");
  const size_t d = features[0].size();
  std::vector<int> seen(classes.size(), 0);
  for (size_t i = 0; i < features.size(); ++i) {
    if (features[i].size() != d) throw std::invalid_argument("train: feature rows differ in length");
    if (labels[i] < 0 || labels[i] >= static_cast<int>(classes.size())) throw std::invalid_argument("train: label out of range");
    seen[static_cast<size_t>(labels[i])] = 1;
  }
  for (size_t c = 0; c < classes.size(); ++c)
    if (!seen[c]) throw std::invalid_argument("train: class " + classes[c] + " has no example");
  // Standardise: zero mean, unit deviation per feature (deviation floored so constant features stay finite).
  std::vector<double> mean(d, 0.0), var(d, 0.0);
  for (const auto& r : features)
    for (size_t k = 0; k < d; ++k) mean[k] += r[k];
  for (double& m : mean) m /= static_cast<double>(features.size());
  for (const auto& r : features)
    for (size_t k = 0; k < d; ++k) var[k] += (r[k] - mean[k]) * (r[k] - mean[k]);
  std::vector<double> scale(d);
  for (size_t k = 0; k < d; ++k) scale[k] = std::max(1e-6, std::sqrt(var[k] / static_cast<double>(features.size())));

  const size_t n = features.size();
  std::vector<svm_node> nodes(n * (d + 1));
  std::vector<svm_node*> rows(n);
  std::vector<double> y(n);
  for (size_t i = 0; i < n; ++i) {
    svm_node* r = nodes.data() + i * (d + 1);
    for (size_t k = 0; k < d; ++k) r[k] = {static_cast<int>(k + 1), (features[i][k] - mean[k]) / scale[k]};
    r[d] = {-1, 0.0};
    rows[i] = r;
    y[i] = labels[i];
  }
  svm_problem prob{static_cast<int>(n), y.data(), rows.data()};
  svm_parameter param{};
  param.svm_type = C_SVC;
  param.kernel_type = RBF;
  param.gamma = sp.gamma > 0 ? sp.gamma : 1.0 / static_cast<double>(d);
  param.C = sp.C;
  param.cache_size = sp.cache_mb;
  param.eps = sp.eps;
  param.shrinking = 1;
  param.probability = 0;
  if (const char* e = svm_check_parameter(&prob, &param)) throw std::invalid_argument(std::string("train: libsvm: ") + e);
  svm_set_print_string_function(&quiet);
  std::unique_ptr<svm_model, Deleter> trained(svm_train(&prob, &param));
  if (!trained) throw std::runtime_error("train: libsvm returned no model");

  // Round trip through the files, so the result owns its support vectors and equals the shipped model.
  UrbanClassifier tmp;
  tmp.model_ = std::move(trained);
  tmp.classes_ = classes;
  tmp.fp_ = fp;
  tmp.mean_ = mean;
  tmp.cost_ = sp.C;
  tmp.gamma_ = param.gamma;
  tmp.inv_scale_.resize(d);
  for (size_t k = 0; k < d; ++k) tmp.inv_scale_[k] = 1.0 / scale[k];
  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("masa-urban-svm-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
  fs::create_directories(dir);
  const fs::path file = dir / "m.model";
  tmp.save(file);
  UrbanClassifier out = load(file);
  std::error_code ec;
  fs::remove_all(dir, ec);
  return out;
}

}  // namespace masa::classification
