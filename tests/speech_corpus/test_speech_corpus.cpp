#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>

#include "masa/speech_corpus/prompt_processing.hpp"
#include "masa/speech_corpus/speech_corpus.hpp"

namespace fs = std::filesystem;
using masa::speech::CorpusError;
using masa::speech::CorpusOptions;
using masa::speech::PromptSubset;
using masa::speech::SpeechCorpus;
using ::testing::HasSubstr;

namespace {

const fs::path kSounds = "/usr/share/asterisk/sounds";

// The en voice's own folder (asterisk-core-sounds-en-g722 installs en_US_f_Allison; the "en"
// link exists only with the recommended package, which setup.sh does not install).
fs::path en_dir() {
  for (const auto& e : fs::directory_iterator(kSounds)) {
    if (e.path().filename().string().rfind("en_", 0) == 0) return e.path();
  }
  return kSounds / "en_US_f_Allison";
}

// A fake voice's folder, named as the packages name theirs.
std::string folder_of(const std::string& voice) { return voice + "_XX_f_Test"; }

// A scratch folder removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    static int counter = 0;
    path = fs::temp_directory_path() /
           ("masa-speech-test-" + std::to_string(getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// A small sounds root made of real en prompts (plus the files the corpus must leave out), so
// the decoding and caching tests run in well under a second.
struct FakeRoot {
  TempDir root, cache;
  FakeRoot(std::vector<std::string> voices = {"en"}) {
    const std::vector<std::string> prompts = {"hello-world.g722", "goodbye.g722",   "vm-intro.g722",
                                              "digits/1.g722",    "digits/7.g722",  "conf-getpin.g722",
                                              "beep.g722",        "silence/1.g722", "tt-monkeys.g722"};
    for (const auto& v : voices) {
      for (const auto& p : prompts) {
        fs::create_directories((root.path / folder_of(v) / p).parent_path());
        fs::copy_file(en_dir() / p, root.path / folder_of(v) / p);
      }
    }
  }
  CorpusOptions options() const {
    CorpusOptions o;
    o.sounds_root = root.path;
    o.klettres_root.clear();
    o.ktuberling_root.clear();
    o.cache_dir = cache.path;
    return o;
  }
};

CorpusOptions real_options() {
  CorpusOptions o;
  o.cache_dir = MASA_TEST_CACHE_DIR;
  return o;
}

double rms(const std::vector<float>& x, size_t a, size_t b) {
  double s = 0.0;
  for (size_t i = a; i < b; ++i) s += static_cast<double>(x[i]) * x[i];
  return b > a ? std::sqrt(s / static_cast<double>(b - a)) : 0.0;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const CorpusError& e) {
    return e.what();
  }
  return "(no CorpusError)";
}

}  // namespace

TEST(SpeechCorpus, ListsTheInstalledVoices) {
  SpeechCorpus corpus(real_options());
  const auto voices = corpus.voices();
  ASSERT_GE(voices.size(), 5u);
  EXPECT_EQ(std::vector<std::string>(voices.begin(), voices.begin() + 5),
            (std::vector<std::string>{"en", "es", "fr", "it", "ru"}));
  // klettres-data and ktuberling-data: one talker per wideband language folder.
  EXPECT_THAT(voices, ::testing::IsSupersetOf({"klettres-de", "klettres-en_GB", "klettres-ru", "ktuberling-de",
                                               "ktuberling-sr", "ktuberling-ru"}));
  // Narrowband folders (8 kHz WAV) and copies of another folder (sr@latin = sr) are left out.
  for (const char* v : {"ktuberling-es", "ktuberling-it", "ktuberling-sv", "ktuberling-sr@latin"}) {
    EXPECT_THAT(voices, ::testing::Not(::testing::Contains(v))) << v;
  }
  const auto training = corpus.training_voices();
  EXPECT_GE(training.size(), 30u);
  EXPECT_THAT(training, ::testing::IsSupersetOf({"en", "es", "fr", "it", "klettres-de", "ktuberling-de"}));
  for (const char* v : {"ru", "klettres-ru", "ktuberling-ru", masa::speech::kValidationVoice}) {
    EXPECT_THAT(training, ::testing::Not(::testing::Contains(v))) << v;
  }
  EXPECT_EQ(corpus.evaluation_voices(), (std::vector<std::string>{"ru"}));
  EXPECT_EQ(corpus.validation_voices(), (std::vector<std::string>{masa::speech::kValidationVoice}));
  EXPECT_TRUE(masa::speech::is_evaluation_voice("ru"));
  for (const char* v : {"en", "es", "fr", "it"}) EXPECT_FALSE(masa::speech::is_evaluation_voice(v)) << v;
  EXPECT_GT(corpus.prompt_files("ru").size(), 400u);
}

TEST(SpeechCorpus, NeverUsesTheLanguageLinks) {
  // A root with only an "en" folder (what the recommended package's link looks like) has no voice.
  TempDir root, cache;
  fs::create_directories(root.path / "en");
  fs::copy_file(en_dir() / "hello-world.g722", root.path / "en" / "hello-world.g722");
  CorpusOptions o;
  o.sounds_root = root.path;
  o.klettres_root.clear();
  o.ktuberling_root.clear();
  o.cache_dir = cache.path;
  EXPECT_THAT(error_of([&] { SpeechCorpus c(o); }), HasSubstr("no voices found"));
}

TEST(SpeechCorpus, DecodesKlettresAndKtuberlingAt16kHz) {
  SpeechCorpus corpus(real_options());
  for (const char* v : {"klettres-de", "ktuberling-de"}) {
    const auto infos = corpus.prompts(v);
    ASSERT_GT(infos.size(), 20u) << v;
    const auto x = corpus.load_prompt(v, 0);
    EXPECT_EQ(x.size(), static_cast<size_t>(std::llround(infos[0].duration_s * 16000))) << v;
    EXPECT_NEAR(masa::speech::active_level_db(x, 16000), masa::speech::kActiveLevelDb, 1.0) << v;
    EXPECT_GT(corpus.total_hours(v), 0.005) << v;
  }
  // decode_file reads non-G.722 files through libsndfile at 16 kHz.
  const auto info = corpus.prompts("klettres-de").front();
  const auto raw = SpeechCorpus::decode_file(info.file);
  const double seconds = static_cast<double>(raw.size()) / masa::speech::kCorpusRate;
  EXPECT_GE(seconds, info.duration_s - 1e-3);
  EXPECT_LT(seconds, 10.0);
}

TEST(SpeechCorpus, HeldOutVoicesAreRefusedForTraining) {
  SpeechCorpus corpus(real_options());
  for (const char* v : {"ru", "klettres-ru", "ktuberling-ru"}) {
    EXPECT_THAT(error_of([&] { corpus.make_training_stream(v, 1.0, 16000, 1, PromptSubset::train); }),
                HasSubstr("held out for evaluation"))
        << v;
    EXPECT_THAT(error_of([&] { corpus.make_training_stream(v, 1.0, 16000, 1, PromptSubset::validation); }),
                HasSubstr("held out for evaluation"))
        << v;
  }
  const std::string val = masa::speech::kValidationVoice;
  EXPECT_THAT(error_of([&] { corpus.make_training_stream(val, 1.0, 16000, 1, PromptSubset::train); }),
              HasSubstr("held out for validation"));
  // Its validation subset is the whole voice.
  EXPECT_EQ(corpus.make_training_stream(val, 2.0, 16000, 1, PromptSubset::validation).samples.size(), 32000u);
  for (const auto& p : corpus.prompts(val)) EXPECT_TRUE(p.validation) << p.name;
}

TEST(SpeechCorpus, MissingVoiceNamesItsPackage) {
  FakeRoot fake;
  SpeechCorpus corpus(fake.options());
  EXPECT_THAT(error_of([&] { corpus.prepare("klettres-de"); }), HasSubstr("apt-get install klettres-data"));
  EXPECT_THAT(error_of([&] { corpus.prepare("ktuberling-de"); }), HasSubstr("apt-get install ktuberling-data"));
  EXPECT_THAT(error_of([&] { corpus.prepare("it"); }), HasSubstr("apt-get install asterisk-core-sounds-it-g722"));
}

TEST(SpeechCorpus, DecodesAPromptAt16kHz) {
  const fs::path f = en_dir() / "hello-world.g722";
  const auto x = SpeechCorpus::decode_file(f);
  // G.722 at 64 kbit/s: two 16 kHz samples per byte.
  EXPECT_EQ(x.size(), 2 * fs::file_size(f));
  const double seconds = static_cast<double>(x.size()) / masa::speech::kCorpusRate;
  EXPECT_GT(seconds, 0.8);
  EXPECT_LT(seconds, 3.0);
  EXPECT_GT(rms(x, 0, x.size()), 0.01);
  float peak = 0.0f;
  for (float v : x) peak = std::max(peak, std::abs(v));
  EXPECT_LE(peak, 1.0f);
}

TEST(SpeechCorpus, LeavesOutTonesBeepsAndSilence) {
  FakeRoot fake;
  SpeechCorpus corpus(fake.options());
  std::vector<std::string> names;
  for (const auto& p : corpus.prompt_files("en")) names.push_back(p.lexically_relative(fake.root.path / folder_of("en")).string());
  EXPECT_THAT(names, ::testing::UnorderedElementsAre("hello-world.g722", "goodbye.g722", "vm-intro.g722",
                                                     "digits/1.g722", "digits/7.g722", "conf-getpin.g722"));
}

TEST(SpeechCorpus, TrimsAndNormalisesPrompts) {
  FakeRoot fake;
  SpeechCorpus corpus(fake.options());
  const auto infos = corpus.prompts("en");
  ASSERT_EQ(infos.size(), 6u);
  for (size_t i = 0; i < infos.size(); ++i) {
    const auto x = corpus.load_prompt("en", i);
    EXPECT_EQ(x.size(), static_cast<size_t>(std::llround(infos[i].duration_s * 16000)));
    EXPECT_LE(x.size(), 2 * fs::file_size(infos[i].file)) << infos[i].name;  // the decoded length
    EXPECT_NEAR(masa::speech::active_level_db(x, 16000), masa::speech::kActiveLevelDb, 1.0) << infos[i].name;
    // Trimmed: the first and last 30 ms are not long silences any more.
    ASSERT_FALSE(infos[i].activity.empty());
    EXPECT_LT(infos[i].activity.front().first, 0.1) << infos[i].name;
    EXPECT_GT(infos[i].activity.back().second, infos[i].duration_s - 0.2) << infos[i].name;
  }
  EXPECT_THROW(corpus.load_prompt("en", 6), CorpusError);
}

TEST(SpeechCorpus, StreamDurationIsExactAtEveryRate) {
  FakeRoot fake;
  SpeechCorpus corpus(fake.options());
  for (int rate : {16000, 48000, 44100, 8000}) {
    for (double d : {0.0, 0.37, 3.3, 7.0}) {
      const auto s = corpus.make_stream("en", d, rate, 5);
      EXPECT_EQ(s.samples.size(), static_cast<size_t>(std::llround(d * rate))) << rate << " " << d;
      for (const auto& [a, b] : s.activity) {
        EXPECT_GE(a, 0.0);
        EXPECT_LE(b, d);
        EXPECT_LT(a, b);
      }
    }
  }
  EXPECT_EQ(corpus.speech_stream("en", 2.5, 48000, 1).size(), 120000u);
}

TEST(SpeechCorpus, StreamsAreDeterministicPerSeed) {
  FakeRoot fake;
  SpeechCorpus corpus(fake.options());
  const auto a = corpus.make_stream("en", 6.0, 48000, 42);
  const auto b = corpus.make_stream("en", 6.0, 48000, 42);
  const auto c = corpus.make_stream("en", 6.0, 48000, 43);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.activity, b.activity);
  EXPECT_NE(a.samples, c.samples);
}

TEST(SpeechCorpus, StreamsHavePausesAndActivityMatchesEnergy) {
  FakeRoot fake;
  SpeechCorpus corpus(fake.options());
  const int rate = 16000;
  const auto s = corpus.make_stream("en", 20.0, rate, 7, 0.5, 1.0);
  ASSERT_GE(s.activity.size(), 4u);
  // Pauses between prompts: gaps of at least min_pause minus the 20 ms + 50 ms activity padding
  // and the kept margins.
  int long_gaps = 0;
  for (size_t i = 1; i < s.activity.size(); ++i) {
    EXPECT_GT(s.activity[i].first, s.activity[i - 1].second);
    if (s.activity[i].first - s.activity[i - 1].second >= 0.45) ++long_gaps;
  }
  EXPECT_GE(long_gaps, 4);
  std::vector<bool> active(s.samples.size(), false);
  for (const auto& [a, b] : s.activity) {
    for (auto i = static_cast<size_t>(a * rate); i < static_cast<size_t>(b * rate); ++i) active[i] = true;
  }
  double e_in = 0, e_out = 0;
  size_t n_in = 0, n_out = 0;
  for (size_t i = 0; i < s.samples.size(); ++i) {
    const double p = static_cast<double>(s.samples[i]) * s.samples[i];
    (active[i] ? e_in : e_out) += p;
    ++(active[i] ? n_in : n_out);
  }
  ASSERT_GT(n_out, static_cast<size_t>(4 * rate));  // several seconds of pause
  const double ratio_db = 10 * std::log10((e_in / static_cast<double>(n_in)) / (e_out / static_cast<double>(n_out) + 1e-20));
  EXPECT_GT(ratio_db, 30.0);
  EXPECT_NEAR(masa::speech::active_level_db(s.samples, rate), masa::speech::kActiveLevelDb, 1.5);
}

TEST(SpeechCorpus, SecondConstructionReusesTheCache) {
  FakeRoot fake;
  std::vector<float> first;
  {
    SpeechCorpus corpus(fake.options());
    EXPECT_EQ(corpus.stats().decoder_runs, 0);  // constructing decodes nothing
    first = corpus.speech_stream("en", 4.0, 16000, 3);
    EXPECT_EQ(corpus.stats().decoder_runs, 1);
    EXPECT_EQ(corpus.stats().prompts_decoded, 6);
    EXPECT_EQ(corpus.stats().cache_writes, 1);
    corpus.speech_stream("en", 4.0, 16000, 4);
    EXPECT_EQ(corpus.stats().decoder_runs, 1);  // held in memory
  }
  {
    SpeechCorpus corpus(fake.options());
    EXPECT_EQ(corpus.speech_stream("en", 4.0, 16000, 3), first);
    EXPECT_EQ(corpus.stats().decoder_runs, 0);
    EXPECT_EQ(corpus.stats().cache_loads, 1);
  }
  // No temp files are left behind.
  int files = 0;
  for (const auto& e : fs::directory_iterator(fake.cache.path)) {
    EXPECT_EQ(e.path().extension(), ".bin") << e.path();
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST(SpeechCorpus, StaleOrDamagedCacheIsRebuilt) {
  FakeRoot fake;
  { SpeechCorpus(fake.options()).prepare("en"); }
  // A prompt added to the package: the cache no longer matches.
  fs::copy_file(en_dir() / "digits/9.g722", fake.root.path / folder_of("en") / "digits/9.g722");
  {
    SpeechCorpus corpus(fake.options());
    corpus.prepare("en");
    EXPECT_EQ(corpus.stats().decoder_runs, 1);
    EXPECT_EQ(corpus.prompts("en").size(), 7u);
  }
  // A truncated cache file (e.g. a crash of an older writer).
  fs::path cache_file;
  for (const auto& e : fs::directory_iterator(fake.cache.path)) cache_file = e.path();
  fs::resize_file(cache_file, fs::file_size(cache_file) / 2);
  {
    SpeechCorpus corpus(fake.options());
    corpus.prepare("en");
    EXPECT_EQ(corpus.stats().decoder_runs, 1);
    EXPECT_EQ(corpus.stats().cache_loads, 0);
  }
  {
    SpeechCorpus corpus(fake.options());
    corpus.prepare("en");
    EXPECT_EQ(corpus.stats().decoder_runs, 0);
  }
}

TEST(SpeechCorpus, MissingPackagesNameThem) {
  TempDir empty;
  CorpusOptions o;
  o.sounds_root = empty.path;
  o.klettres_root = empty.path / "klettres";
  o.ktuberling_root = empty.path / "ktuberling";
  const std::string msg = error_of([&] { SpeechCorpus c(o); });
  EXPECT_THAT(msg, HasSubstr("no voices found under " + empty.path.string()));
  for (const char* v : {"en", "es", "fr", "it", "ru"}) {
    EXPECT_THAT(msg, HasSubstr(std::string("asterisk-core-sounds-") + v + "-g722"));
  }
  EXPECT_THAT(msg, HasSubstr("klettres-data ktuberling-data"));
  o.sounds_root = empty.path / "does-not-exist";
  EXPECT_THAT(error_of([&] { SpeechCorpus c(o); }), HasSubstr("install the Debian packages"));
}

TEST(SpeechCorpus, UnknownOrUninstalledVoiceListsTheInstalledOnes) {
  FakeRoot fake;
  SpeechCorpus corpus(fake.options());
  const std::string unknown = error_of([&] { corpus.make_stream("de", 1.0, 16000, 1); });
  EXPECT_THAT(unknown, HasSubstr("unknown voice 'de'"));
  EXPECT_THAT(unknown, HasSubstr("installed voices: en"));
  const std::string missing = error_of([&] { corpus.speech_stream("ru", 1.0, 16000, 1); });
  EXPECT_THAT(missing, HasSubstr("voice 'ru' is not installed"));
  EXPECT_THAT(missing, HasSubstr("asterisk-core-sounds-ru-g722"));
  EXPECT_THAT(missing, HasSubstr("installed voices: en"));
  EXPECT_THAT(error_of([&] { corpus.prompt_files("xx"); }), HasSubstr("unknown voice 'xx'"));
}

TEST(SpeechCorpus, BadStreamParametersAreRejected) {
  FakeRoot fake;
  SpeechCorpus corpus(fake.options());
  EXPECT_THAT(error_of([&] { corpus.make_stream("en", -1.0, 16000, 1); }), HasSubstr("duration_s"));
  EXPECT_THAT(error_of([&] { corpus.make_stream("en", NAN, 16000, 1); }), HasSubstr("duration_s"));
  EXPECT_THAT(error_of([&] { corpus.make_stream("en", 1.0, 0, 1); }), HasSubstr("sample_rate"));
  EXPECT_THAT(error_of([&] { corpus.make_stream("en", 1.0, 16000, 1, 0.8, 0.2); }), HasSubstr("min_pause_s"));
  EXPECT_THAT(error_of([&] { corpus.make_stream("en", 1.0, 16000, 1, -0.1, 0.2); }), HasSubstr("min_pause_s"));
}

TEST(SpeechCorpus, MissingDecoderIsNamed) {
  FakeRoot fake;
  CorpusOptions o = fake.options();
  o.ffmpeg = "/nonexistent/ffmpeg";
  SpeechCorpus corpus(o);
  const std::string msg = error_of([&] { corpus.prepare("en"); });
  EXPECT_THAT(msg, HasSubstr("cannot run '/nonexistent/ffmpeg'"));
  EXPECT_THAT(msg, HasSubstr("apt-get install ffmpeg"));
}

TEST(SpeechCorpus, EvaluationVoiceIsKeptOutOfTraining) {
  FakeRoot fake({"en", "ru"});
  SpeechCorpus corpus(fake.options());
  EXPECT_EQ(corpus.training_voices(), (std::vector<std::string>{"en"}));
  EXPECT_EQ(corpus.evaluation_voices(), (std::vector<std::string>{"ru"}));
  const std::string msg = error_of([&] { corpus.make_training_stream("ru", 1.0, 16000, 1, PromptSubset::train); });
  EXPECT_THAT(msg, HasSubstr("'ru' is held out for evaluation"));
  EXPECT_THAT(msg, HasSubstr("train and validate on: en"));
  EXPECT_THAT(error_of([&] { corpus.make_training_stream("en", 1.0, 16000, 1, PromptSubset::all); }),
              HasSubstr("train or validation"));
  EXPECT_EQ(corpus.make_training_stream("en", 1.0, 16000, 1, PromptSubset::train).samples.size(), 16000u);
  // Evaluation streams from ru work through the ordinary call.
  EXPECT_EQ(corpus.make_stream("ru", 1.0, 48000, 1).samples.size(), 48000u);
}

TEST(SpeechCorpus, UnwritableCacheStillWorksFromMemory) {
  FakeRoot fake;
  CorpusOptions o = fake.options();
  // A regular file where the cache folder should be: nothing can be created under it.
  const fs::path blocker = fake.cache.path / "not-a-dir";
  std::ofstream(blocker) << "x";
  o.cache_dir = blocker / "cache";
  SpeechCorpus corpus(o);
  EXPECT_EQ(corpus.speech_stream("en", 2.0, 16000, 1).size(), 32000u);
  EXPECT_EQ(corpus.stats().decoder_runs, 1);
  EXPECT_EQ(corpus.stats().cache_writes, 0);
}
