// freqselect: urban-sound class of the reference mic → the frequencies soundloc must ignore
// (paper §"Frequency Selection based on Source Type", docs/design.md §12.2, docs/decisions.md D4).
// A thin adapter: features and classifier are masa::classification; this file binds them to
// ports and topics.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "masa/classification/urban_classifier.hpp"
#include "masa/runtime/registry.hpp"

namespace masa::agents {

class FreqSelect : public rt::Agent {
 public:
  void declare(rt::Declaration& d) override {
    d.doc(
        "Urban-sound classification of the reference mic: 12 MFCCs of the last 1.984 s (93 blocks, 0.25 s fades), "
        "standardised, RBF SVM (libsvm) over car_horn, siren, dog_bark, gun_shot, drilling, other. Every "
        "time_between_predictions, when the window's RMS reaches vad_threshold, it publishes the class on "
        "/masa/sound_class; the class' dominant frequencies go to /doafrequencies when the class changes and again "
        "every republish_period, so a soundloc that joins late gets the current mask.");
    in_ = &d.audio_input("mic", {rt::kSampleRate, 1, "the reference mic (mic0), 48 kHz mono"});
    freq_pub_ = &d.publisher<msg::Frequencies>("/doafrequencies", "frequencies (Hz) of the current class for soundloc to mask; empty = none");
    class_pub_ = &d.publisher<msg::SoundClass>("/masa/sound_class", "predicted class and each class' decision value");
    d.param("model", &model_path_, "libsvm model (next to it: <stem>.features.json); relative paths are under the data folder");
    d.param("frequencies", &freq_path_, "class -> frequencies (Hz) table; empty = <model stem>.frequencies.json");
    d.param("time_between_predictions", &period_s_, "time between two classifications").unit("s").range(0.05, 60.0);
    d.param("vad_threshold", &vad_threshold_, "least RMS of the window for a classification (silence gives none)").range(0.0, 1.0);
    d.param("republish_period", &republish_s_, "the current frequencies are published again this often").unit("s").range(0.1, 600.0);
    predict_timer_ = &d.timer("predict", "classifies the last window when it is loud enough", period_s_,
                              [this](rt::TimePoint now) { predict(now); });
    republish_timer_ = &d.timer("republish", "publishes the current class' frequencies again", republish_s_,
                                [this](rt::TimePoint now) { republish(now); });
    predictions_ = &d.counter("predictions", "windows classified");
    silent_ = &d.counter("silent_windows", "windows below vad_threshold (no prediction)");
    changes_ = &d.counter("class_changes", "times the predicted class changed");
  }

  void configure(const rt::ConfigureContext& ctx) override {
    const auto model_file = ctx.resolve(model_path_);
    try {
      clf_ = classification::UrbanClassifier::load(model_file);
    } catch (const classification::ModelError& e) {
      throw rt::ConfigError(std::string("freqselect: ") + e.what());
    }
    const auto& fp = clf_.feature_params();
    if (fp.mfcc.sample_rate != rt::kSampleRate)
      throw rt::ConfigError("freqselect: " + model_file.string() + " expects " + std::to_string(fp.mfcc.sample_rate) +
                            " Hz audio; the mic port is 48000 Hz");
    if (clf_.classes().size() > msg::kMaxSoundClasses)
      throw rt::ConfigError("freqselect: " + model_file.string() + " has more than 16 classes");
    for (const auto& name : clf_.classes())
      if (name.empty() || name.size() > msg::SoundClass{}.class_name.capacity())
        throw rt::ConfigError("freqselect: " + model_file.string() + ": class names must have 1..32 characters ('" + name + "')");
    load_frequencies(freq_path_.empty() ? default_frequencies_file(model_file) : ctx.resolve(freq_path_));
    features_.configure(fp);
    window_.assign(static_cast<size_t>(fp.window_samples), 0.0f);
    ring_.assign(static_cast<size_t>(fp.window_samples), 0.0f);
    feat_.assign(features_.feature_count(), 0.0f);
    scores_.assign(clf_.classes().size(), 0.0f);
    predict_timer_->set_period(period_s_);
    republish_timer_->set_period(republish_s_);
    if (ctx.info)
      ctx.info("freqselect: " + model_file.string() + " (" + std::to_string(clf_.classes().size()) + " classes, " +
             std::to_string(clf_.support_vectors()) + " support vectors)");
    reset();
  }

  void activate() override { reset(); }

  void process(const rt::Block&) override {
    auto x = in_->channel(0);
    const size_t n = ring_.size();
    for (float v : x) {
      ring_[pos_] = std::isfinite(v) ? v : 0.0f;
      pos_ = pos_ + 1 == n ? 0 : pos_ + 1;
    }
    filled_ = std::min(n, filled_ + x.size());
  }

  int current_class() const { return current_; }

 private:
  static std::filesystem::path default_frequencies_file(const std::filesystem::path& model) {
    auto p = model;
    if (p.extension() == ".model") p.replace_extension();
    p += ".frequencies.json";
    return p;
  }

  void load_frequencies(const std::filesystem::path& file) {
    auto fail = [&](const std::string& what) { return rt::ConfigError("freqselect: " + file.string() + ": " + what); };
    std::ifstream in(file);
    if (!in) throw fail("class frequency table not found or unreadable (written by `masa train-urban`)");
    nlohmann::json j;
    try {
      in >> j;
    } catch (const std::exception& e) {
      throw fail(std::string("not valid JSON: ") + e.what());
    }
    if (!j.is_object() || !j.contains("classes") || !j["classes"].is_object())
      throw fail("expected an object with \"classes\": {class name: [Hz, ...]}");
    table_.assign(clf_.classes().size(), {});
    for (size_t c = 0; c < clf_.classes().size(); ++c) {
      const auto& name = clf_.classes()[c];
      if (!j["classes"].contains(name)) throw fail("no entry for class '" + name + "' of the model");
      const auto& list = j["classes"][name];
      if (!list.is_array()) throw fail("class '" + name + "' must map to a list of frequencies in Hz");
      for (const auto& v : list) {
        if (!v.is_number() || !(v.get<double>() > 0) || v.get<double>() >= rt::kSampleRate / 2.0)
          throw fail("class '" + name + "': every frequency must be a number in (0, 24000) Hz");
        if (!table_[c].push_back(v.get<float>())) throw fail("class '" + name + "' lists more than 128 frequencies");
      }
    }
  }

  void reset() {
    std::fill(ring_.begin(), ring_.end(), 0.0f);
    pos_ = 0;
    filled_ = 0;
    current_ = -1;
  }

  void predict(rt::TimePoint now) {
    if (filled_ < ring_.size()) return;  // not 2 s of audio yet
    const size_t n = ring_.size();
    // Oldest sample first.
    std::copy(ring_.begin() + static_cast<long>(pos_), ring_.end(), window_.begin());
    std::copy(ring_.begin(), ring_.begin() + static_cast<long>(pos_), window_.begin() + static_cast<long>(n - pos_));
    if (classification::rms(window_) < vad_threshold_) {
      silent_->add();
      return;
    }
    features_.compute(window_, feat_);
    const int cls = clf_.predict(feat_, scores_);
    predictions_->add();
    msg::SoundClass m;
    const std::string& name = clf_.classes()[static_cast<size_t>(cls)];
    for (char ch : name) m.class_name.push_back(ch);  // fits: names are checked at load
    m.decision_values.assign(scores_);
    m.header = now.header();
    class_pub_->publish(m);
    if (cls != current_) {
      current_ = cls;
      changes_->add();
      publish_frequencies(now);
    }
  }

  void republish(rt::TimePoint now) {
    if (current_ >= 0) publish_frequencies(now);
  }

  void publish_frequencies(rt::TimePoint now) {
    msg::Frequencies f;
    f.w = table_[static_cast<size_t>(current_)];
    f.size = static_cast<uint16_t>(f.w.size());
    f.header = now.header();
    freq_pub_->publish(f);
  }

  rt::AudioInput* in_ = nullptr;
  rt::Publisher<msg::Frequencies>* freq_pub_ = nullptr;
  rt::Publisher<msg::SoundClass>* class_pub_ = nullptr;
  rt::Timer* predict_timer_ = nullptr;
  rt::Timer* republish_timer_ = nullptr;
  rt::Counter* predictions_ = nullptr;
  rt::Counter* silent_ = nullptr;
  rt::Counter* changes_ = nullptr;
  std::string model_path_ = "models/urban-svm.model";
  std::string freq_path_;
  double period_s_ = 0.5;
  double vad_threshold_ = 0.005;
  double republish_s_ = 2.0;

  classification::UrbanClassifier clf_;
  classification::WindowToFeatures features_;
  std::vector<msg::FixedVector<float, msg::kMaxFrequencies>> table_;
  std::vector<float> ring_, window_, feat_, scores_;
  size_t pos_ = 0, filled_ = 0;
  int current_ = -1;
};

}  // namespace masa::agents

MASA_REGISTER_AGENT(masa::agents::FreqSelect, "freqselect")
