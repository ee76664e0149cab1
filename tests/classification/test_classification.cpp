// MFCC features (librosa's conventions), the SVM wrapper and the peak picker.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>
#include <unistd.h>

#include "masa/classification/audio_to_mfcc.hpp"
#include "masa/classification/spectrum_to_peaks.hpp"
#include "masa/classification/urban_classifier.hpp"

using namespace masa::classification;
namespace fs = std::filesystem;

namespace {
std::vector<float> tone(double hz, double amp, size_t n, int fs = 48000) {
  std::vector<float> x(n);
  for (size_t i = 0; i < n; ++i) x[i] = static_cast<float>(amp * std::sin(2 * std::numbers::pi * hz * static_cast<double>(i) / fs));
  return x;
}
fs::path temp_dir(const std::string& name) {
  auto d = fs::temp_directory_path() / ("masa-cls-test-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
std::string load_error(const fs::path& model) {
  try {
    UrbanClassifier::load(model);
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}
// A small separable 3-class problem: clusters around three centres in 12 dimensions.
void toy_problem(std::vector<std::vector<float>>& x, std::vector<int>& y, int n, uint64_t seed) {
  std::mt19937_64 g(seed);
  std::normal_distribution<float> nd(0.0f, 1.0f);
  for (int i = 0; i < n; ++i) {
    const int c = i % 3;
    std::vector<float> v(12);
    for (size_t k = 0; k < v.size(); ++k) v[k] = nd(g) + (static_cast<int>(k % 3) == c ? 2.5f : 0.0f) + 10.0f * static_cast<float>(k);
    x.push_back(v);
    y.push_back(c);
  }
}
FeatureParams tiny_features() {
  // 12 features: 1 MFCC x 12 frames.
  FeatureParams fp;
  fp.mfcc.n_mfcc = 1;
  fp.window_samples = 11 * fp.mfcc.hop;
  fp.fade_s = 0.01;
  return fp;
}
}  // namespace

TEST(MelScale, SlaneyFormulaAsLibrosa) {
  EXPECT_NEAR(hz_to_mel_slaney(0.0), 0.0, 1e-12);
  EXPECT_NEAR(hz_to_mel_slaney(440.0), 6.6, 1e-12);      // linear part: f / (200/3)
  EXPECT_NEAR(hz_to_mel_slaney(1000.0), 15.0, 1e-12);    // the break point
  EXPECT_NEAR(hz_to_mel_slaney(2000.0), 15.0 + std::log(2.0) * 27.0 / std::log(6.4), 1e-9);
  EXPECT_NEAR(hz_to_mel_slaney(6400.0), 42.0, 1e-9);     // 27 log-steps of 6.4^(1/27) above 1 kHz
  for (double f : {10.0, 700.0, 999.0, 1000.0, 1234.5, 8000.0, 24000.0}) EXPECT_NEAR(mel_to_hz_slaney(hz_to_mel_slaney(f)), f, 1e-6 * f);
}

TEST(MelFilterbank, TrianglesWithSlaneyNormalisation) {
  MfccParams p;
  const auto bank = mel_filterbank(p);
  ASSERT_EQ(bank.size(), 128u);
  const double bin = 48000.0 / 1024;
  const double m1 = hz_to_mel_slaney(24000.0);
  int empty = 0;
  for (size_t m = 0; m < bank.size(); ++m) {
    if (bank[m].weights.empty()) {
      ++empty;
      continue;
    }
    const double lo = mel_to_hz_slaney(m1 * static_cast<double>(m) / 129.0);
    const double mid = mel_to_hz_slaney(m1 * static_cast<double>(m + 1) / 129.0);
    const double hi = mel_to_hz_slaney(m1 * static_cast<double>(m + 2) / 129.0);
    // Every weight is the triangle at that bin times 2 / width.
    for (size_t i = 0; i < bank[m].weights.size(); ++i) {
      const double f = (bank[m].first_bin + static_cast<double>(i)) * bin;
      const double tri = std::max(0.0, std::min((f - lo) / (mid - lo), (hi - f) / (hi - mid)));
      EXPECT_NEAR(bank[m].weights[i], tri * 2.0 / (hi - lo), 1e-7) << "band " << m << " bin " << i;
      EXPECT_GT(f, lo);
      EXPECT_LT(f, hi);
    }
  }
  // At 48 kHz / 1024 the narrowest triangles (63 Hz wide) still cover a bin: none is empty.
  EXPECT_EQ(empty, 0);
  EXPECT_FALSE(bank.back().weights.empty());
}

TEST(Mfcc, FrameCountAndLayoutFollowLibrosa) {
  AudioToMfcc m;
  m.configure(MfccParams{}, 93 * 1024);
  EXPECT_EQ(m.frames(), 49u);  // 1 + 95232 / 1968 (centred frames)
  EXPECT_EQ(m.feature_count(), 12u * 49u);
}

TEST(Mfcc, SilenceGivesTheAminFloorInC0Only) {
  // All mel energies are amin = 1e-10 -> -100 dB; DCT-II ortho of a constant: c0 = -100 sqrt(128).
  AudioToMfcc m;
  m.configure(MfccParams{}, 20000);
  std::vector<float> x(20000, 0.0f), out(m.feature_count());
  m.compute(x, out);
  for (size_t t = 0; t < m.frames(); ++t) {
    EXPECT_NEAR(out[t], -100.0 * std::sqrt(128.0), 1e-3);
    for (size_t c = 1; c < 12; ++c) EXPECT_NEAR(out[c * m.frames() + t], 0.0, 1e-3);
  }
}

TEST(Mfcc, MatchesADirectComputation) {
  // Independent slow path: zero-padded centred frames, periodic Hann, O(N^2) DFT in double,
  // the filterbank, dB with top_db over the whole spectrogram, DCT-II ortho.
  MfccParams p;
  p.n_mels = 40;
  p.n_mfcc = 6;
  const size_t n = 6000;
  std::vector<float> x(n);
  std::mt19937 g(3);
  std::normal_distribution<float> nd;
  for (size_t i = 0; i < n; ++i) x[i] = 0.1f * nd(g) + 0.3f * static_cast<float>(std::sin(0.07 * static_cast<double>(i)));
  AudioToMfcc m;
  m.configure(p, n);
  std::vector<float> out(m.feature_count());
  m.compute(x, out);
  const auto bank = mel_filterbank(p);
  const size_t T = m.frames(), N = 1024;
  std::vector<std::vector<double>> mel(T, std::vector<double>(40));
  double mx = -1e300;
  for (size_t t = 0; t < T; ++t) {
    std::vector<double> pw(N / 2 + 1);
    for (size_t k = 0; k <= N / 2; ++k) {
      double re = 0, im = 0;
      for (size_t i = 0; i < N; ++i) {
        const long j = static_cast<long>(t * 1968 + i) - 512;
        if (j < 0 || j >= static_cast<long>(n)) continue;
        const double w = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * static_cast<double>(i) / N);
        const double a = -2 * std::numbers::pi * static_cast<double>(k * i) / N;
        re += x[static_cast<size_t>(j)] * w * std::cos(a);
        im += x[static_cast<size_t>(j)] * w * std::sin(a);
      }
      pw[k] = re * re + im * im;
    }
    for (size_t b = 0; b < 40; ++b) {
      double s = 0;
      for (size_t i = 0; i < bank[b].weights.size(); ++i) s += bank[b].weights[i] * pw[static_cast<size_t>(bank[b].first_bin) + i];
      mel[t][b] = 10 * std::log10(std::max(1e-10, s));
      mx = std::max(mx, mel[t][b]);
    }
  }
  for (size_t t = 0; t < T; ++t)
    for (size_t c = 0; c < 6; ++c) {
      double s = 0;
      for (size_t b = 0; b < 40; ++b)
        s += std::max(mel[t][b], mx - 80.0) * std::cos(std::numbers::pi * static_cast<double>(c) * (2.0 * b + 1) / 80.0);
      s *= c == 0 ? std::sqrt(1.0 / 40) : std::sqrt(2.0 / 40);
      EXPECT_NEAR(out[c * T + t], s, 2e-3 * std::max(1.0, std::abs(s))) << "c " << c << " t " << t;
    }
}

TEST(Mfcc, BadParametersNameTheField) {
  MfccParams p;
  p.n_mfcc = 200;
  try {
    validate(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("n_mfcc"), std::string::npos);
  }
  p = {};
  p.n_fft = 1023;
  EXPECT_THROW(validate(p), std::invalid_argument);
}

TEST(WindowToFeatures, FadesSilenceTheEdges) {
  // A loud click in the first sample is faded to zero: same features as without it.
  FeatureParams fp;
  WindowToFeatures f;
  f.configure(fp);
  auto x = tone(1500, 0.1, static_cast<size_t>(fp.window_samples));
  std::vector<float> a(f.feature_count()), b(f.feature_count());
  f.compute(x, a);
  x[0] = 1.0f;
  f.compute(x, b);
  EXPECT_EQ(a, b);
  x[x.size() / 2] = 1.0f;  // in the middle it counts
  f.compute(x, b);
  EXPECT_NE(a, b);
  EXPECT_NEAR(rms(std::vector<float>(100, 0.5f)), 0.5, 1e-9);
}

TEST(WindowToFeatures, SummaryIsEachCoefficientsMeanDeviationAndMaximum) {
  FeatureParams plain;
  FeatureParams with = plain;
  with.summary = true;
  WindowToFeatures a, b;
  a.configure(plain);
  b.configure(with);
  const size_t n_mfcc = static_cast<size_t>(plain.mfcc.n_mfcc);
  ASSERT_EQ(b.feature_count(), a.feature_count() + 3 * n_mfcc);
  auto x = tone(900, 0.1, static_cast<size_t>(plain.window_samples));
  for (size_t i = x.size() / 3; i < x.size() / 2; ++i) x[i] += 0.2f * std::sin(0.7f * static_cast<float>(i));  // a burst
  std::vector<float> fa(a.feature_count()), fb(b.feature_count());
  a.compute(x, fa);
  b.compute(x, fb);
  // The flattened MFCCs come first, unchanged.
  EXPECT_TRUE(std::equal(fa.begin(), fa.end(), fb.begin()));
  const size_t frames = fa.size() / n_mfcc;
  for (size_t c = 0; c < n_mfcc; ++c) {
    double sum = 0, sq = 0, peak = -1e30;
    for (size_t t = 0; t < frames; ++t) {
      const double v = fa[c * frames + t];
      sum += v;
      sq += v * v;
      peak = std::max(peak, v);
    }
    const double mean = sum / static_cast<double>(frames);
    EXPECT_NEAR(fb[fa.size() + 3 * c], mean, 1e-3 * (1 + std::abs(mean)));
    EXPECT_NEAR(fb[fa.size() + 3 * c + 1], std::sqrt(sq / static_cast<double>(frames) - mean * mean), 1e-2);
    EXPECT_EQ(fb[fa.size() + 3 * c + 2], static_cast<float>(peak));
  }
  // A wrong output length is refused, not overrun.
  EXPECT_THROW(b.compute(x, fa), std::invalid_argument);
}

TEST(UrbanClassifier, SummaryFeaturesSurviveSaveAndLoad) {
  FeatureParams fp = tiny_features();
  fp.summary = true;  // 12 flattened + 3 summary values
  std::vector<std::vector<float>> x;
  std::vector<int> y;
  toy_problem(x, y, 90, 3);
  for (auto& v : x) v.insert(v.end(), {v[0], v[1], v[2]});
  const auto dir = temp_dir("summary");
  auto m = UrbanClassifier::train(x, y, {"a", "b", "c"}, fp, SvmTrainParams{});
  m.save(dir / "s.model");
  const auto j = nlohmann::json::parse(std::ifstream(dir / "s.features.json"));
  EXPECT_EQ(j["features"]["summary"], true);
  const auto l = UrbanClassifier::load(dir / "s.model");
  EXPECT_TRUE(l.feature_params().summary);
  EXPECT_EQ(l.feature_count(), 15u);
  // A features file from before the field (none written) loads as the reference's features.
  std::vector<std::vector<float>> xp;
  std::vector<int> yp;
  toy_problem(xp, yp, 90, 4);
  UrbanClassifier::train(xp, yp, {"a", "b", "c"}, tiny_features(), SvmTrainParams{}).save(dir / "old.model");
  auto old = nlohmann::json::parse(std::ifstream(dir / "old.features.json"));
  old["features"].erase("summary");
  std::ofstream(dir / "old.features.json") << old.dump();
  const auto o = UrbanClassifier::load(dir / "old.model");
  EXPECT_FALSE(o.feature_params().summary);
  EXPECT_EQ(o.feature_count(), 12u);
  fs::remove_all(dir);
}

TEST(UrbanClassifier, TrainsSavesLoadsAndMatchesLibsvm) {
  std::vector<std::vector<float>> x, xt;
  std::vector<int> y, yt;
  toy_problem(x, y, 150, 1);
  toy_problem(xt, yt, 90, 2);
  const auto dir = temp_dir("roundtrip");
  auto m = UrbanClassifier::train(x, y, {"a", "b", "c"}, tiny_features(), SvmTrainParams{});
  EXPECT_EQ(m.feature_count(), 12u);
  EXPECT_GT(m.support_vectors(), 0u);
  m.save(dir / "toy.model");
  EXPECT_TRUE(fs::exists(dir / "toy.features.json"));
  auto l = UrbanClassifier::load(dir / "toy.model");
  EXPECT_EQ(l.classes(), (std::vector<std::string>{"a", "b", "c"}));
  int ok = 0;
  std::vector<float> scores(3);
  for (size_t i = 0; i < xt.size(); ++i) {
    const int p = l.predict(xt[i], scores);
    EXPECT_EQ(p, l.predict_with_libsvm(xt[i])) << i;  // the dense path decides as svm_predict
    EXPECT_EQ(p, m.predict(xt[i], scores));
    // The chosen class has the best mean decision value here (no vote ties in a clean problem).
    EXPECT_EQ(p, static_cast<int>(std::max_element(scores.begin(), scores.end()) - scores.begin()));
    ok += p == yt[i];
  }
  EXPECT_GE(ok, 85);
  fs::remove_all(dir);
}

// libsvm loads models through static buffers: `masa doa-protocol -j 2` loading freqselect's
// model on two threads at once corrupted the heap. Loads are serialised now.
TEST(UrbanClassifier, LoadsOnSeveralThreadsAtOnce) {
  std::vector<std::vector<float>> x;
  std::vector<int> y;
  toy_problem(x, y, 150, 1);
  const auto dir = temp_dir("threads");
  UrbanClassifier::train(x, y, {"a", "b", "c"}, tiny_features(), SvmTrainParams{}).save(dir / "toy.model");
  const size_t expected = UrbanClassifier::load(dir / "toy.model").support_vectors();
  std::vector<std::thread> threads;
  std::vector<size_t> got(4, 0);
  for (size_t t = 0; t < got.size(); ++t) {
    threads.emplace_back([&, t] {
      for (int k = 0; k < 25; ++k) got[t] = UrbanClassifier::load(dir / "toy.model").support_vectors();
    });
  }
  for (auto& th : threads) th.join();
  for (size_t n : got) EXPECT_EQ(n, expected);
  fs::remove_all(dir);
}

TEST(UrbanClassifier, LoadErrorsNameTheFile) {
  const auto dir = temp_dir("errors");
  // Missing model.
  auto e = load_error(dir / "none.model");
  EXPECT_NE(e.find((dir / "none.model").string()), std::string::npos) << e;
  EXPECT_NE(e.find("not found"), std::string::npos) << e;
  // A good pair to corrupt.
  std::vector<std::vector<float>> x;
  std::vector<int> y;
  toy_problem(x, y, 60, 1);
  auto m = UrbanClassifier::train(x, y, {"a", "b", "c"}, tiny_features(), SvmTrainParams{});
  m.save(dir / "good.model");
  ASSERT_EQ(load_error(dir / "good.model"), "");
  // Model present, feature file missing.
  fs::copy_file(dir / "good.model", dir / "nofeat.model");
  e = load_error(dir / "nofeat.model");
  EXPECT_NE(e.find("nofeat.features.json"), std::string::npos) << e;
  EXPECT_NE(e.find("missing"), std::string::npos) << e;
  // Corrupt model text.
  fs::copy_file(dir / "good.features.json", dir / "garbage.features.json");
  std::ofstream(dir / "garbage.model") << "this is not a model\n";
  e = load_error(dir / "garbage.model");
  EXPECT_NE(e.find("garbage.model"), std::string::npos) << e;
  EXPECT_NE(e.find("libsvm"), std::string::npos) << e;
  // Corrupt JSON.
  fs::copy_file(dir / "good.model", dir / "badjson.model");
  std::ofstream(dir / "badjson.features.json") << "{\"format\": ";
  e = load_error(dir / "badjson.model");
  EXPECT_NE(e.find("badjson.features.json"), std::string::npos) << e;
  EXPECT_NE(e.find("JSON"), std::string::npos) << e;
  auto mutate = [&](const std::string& name, const std::function<void(nlohmann::json&)>& f) {
    std::ifstream in(dir / "good.features.json");
    nlohmann::json j;
    in >> j;
    f(j);
    fs::copy_file(dir / "good.model", dir / (name + ".model"));
    std::ofstream(dir / (name + ".features.json")) << j.dump();
    return load_error(dir / (name + ".model"));
  };
  // Scaling of the wrong length for the feature parameters.
  e = mutate("size", [](nlohmann::json& j) { j["features"]["mfcc"]["n_mfcc"] = 2; });
  EXPECT_NE(e.find("size.features.json"), std::string::npos) << e;
  EXPECT_NE(e.find("24 features but the scaling has 12"), std::string::npos) << e;
  // A model with more classes than the feature file names.
  e = mutate("cls", [](nlohmann::json& j) { j["classes"] = {"a", "b"}; });
  EXPECT_NE(e.find("cls.model"), std::string::npos) << e;
  EXPECT_NE(e.find("has 3 classes; the feature file names 2"), std::string::npos) << e;
  // A zero scale.
  e = mutate("scale", [](nlohmann::json& j) { j["scaling"]["scale"][3] = 0.0; });
  EXPECT_NE(e.find("scaling entry 3"), std::string::npos) << e;
  // Wrong format tag.
  e = mutate("fmt", [](nlohmann::json& j) { j["format"] = "x"; });
  EXPECT_NE(e.find("'format'"), std::string::npos) << e;
  fs::remove_all(dir);
}

TEST(SpectrumToPeaks, FindsProminentTonesInTheBandOnly) {
  PowerSpectrumAverager a;
  a.configure(16384, 48000);
  std::vector<float> x(48000 * 2, 0.0f);
  std::mt19937 g(5);
  std::normal_distribution<float> nd;
  for (size_t i = 0; i < x.size(); ++i) {
    const double t = static_cast<double>(i) / 48000;
    x[i] = 0.001f * nd(g) + static_cast<float>(0.3 * std::sin(2 * std::numbers::pi * 1229 * t) + 0.1 * std::sin(2 * std::numbers::pi * 2478 * t) +
                                                0.3 * std::sin(2 * std::numbers::pi * 500 * t) +    // below the band
                                                1e-5 * std::sin(2 * std::numbers::pi * 3000 * t));  // too weak
  }
  a.add(x);
  const auto p = spectrum_to_peaks(a.mean(), a.bin_hz());
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NEAR(p[0].hz, 1229, 1.0);
  EXPECT_NEAR(p[1].hz, 2478, 1.0);
  EXPECT_NEAR(p[0].level_db, 0.0, 1e-9);
  EXPECT_NEAR(p[1].level_db, 20 * std::log10(0.1 / 0.3), 1.5);  // Hann scalloping, partly undone by the parabola
  // Broadband noise alone has no dominant peak.
  PowerSpectrumAverager n;
  n.configure(16384, 48000);
  for (auto& v : x) v = nd(g);
  n.add(x);
  EXPECT_TRUE(spectrum_to_peaks(n.mean(), n.bin_hz()).empty());
}

// libsvm's own reader trusts the header and crashed on a model one support-vector line short
// (7 of 500 fuzzed files): the file is checked first, and every truncation is an error.
TEST(UrbanClassifier, TruncatedOrInconsistentModelsAreRefusedNotCrashed) {
  const auto dir = temp_dir("truncated");
  std::vector<std::vector<float>> x;
  std::vector<int> y;
  toy_problem(x, y, 60, 2);
  auto m = UrbanClassifier::train(x, y, {"a", "b", "c"}, tiny_features(), SvmTrainParams{});
  m.save(dir / "good.model");
  std::ifstream in(dir / "good.model");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  auto with_text = [&](const std::string& name, const std::string& t) {
    fs::copy_file(dir / "good.features.json", dir / (name + ".features.json"), fs::copy_options::overwrite_existing);
    std::ofstream(dir / (name + ".model"), std::ios::trunc) << t;
    return load_error(dir / (name + ".model"));
  };
  // One support vector short.
  std::string short_one = text.substr(0, text.rfind('\n', text.size() - 2) + 1);
  auto e = with_text("short", short_one);
  EXPECT_NE(e.find("short.model: line"), std::string::npos) << e;
  EXPECT_NE(e.find("is missing"), std::string::npos) << e;
  // Counts that do not add up.
  std::string bad_total = text;
  const auto at = bad_total.find("total_sv ");
  ASSERT_NE(at, std::string::npos);
  bad_total.insert(at + 9, "9");
  e = with_text("total", bad_total);
  EXPECT_NE(e.find("nr_sv adds up to"), std::string::npos) << e;
  // A non-number in a support vector.
  std::string nan = text;
  nan.replace(nan.rfind(':') + 1, 1, "x");
  e = with_text("nan", nan);
  EXPECT_NE(e.find("is not index:value"), std::string::npos) << e;
  // Found by fuzz/fuzz_libsvm_model (LeakSanitizer): a header key given twice made libsvm leak
  // the first array it allocated for it.
  std::string twice = text;
  const auto rho = twice.find("rho ");
  ASSERT_NE(rho, std::string::npos);
  twice.insert(rho, twice.substr(rho, twice.find('\n', rho) - rho + 1));
  e = with_text("twice", twice);
  EXPECT_NE(e.find("'rho' given twice"), std::string::npos) << e;
  // Every truncation point (whole file = the good model): an error, never a crash.
  int refused = 0;
  for (size_t cut = 0; cut + 1 < text.size(); cut += std::max<size_t>(1, text.size() / 400)) {
    if (!with_text("cut", text.substr(0, cut)).empty()) ++refused;
  }
  EXPECT_GT(refused, 300);
  EXPECT_EQ(with_text("whole", text), "");
  fs::remove_all(dir);
}
