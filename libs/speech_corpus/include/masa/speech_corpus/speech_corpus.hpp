#pragma once
// Speech from Debian's asterisk-core-sounds-{en,es,fr,it,ru}-g722 packages: real recorded
// telephone prompts (16 kHz G.722), decoded once with the ffmpeg command and cached per voice.
// Prompts are trimmed of leading/trailing silence and normalised to one active speech level,
// then concatenated into seeded streams with natural pauses.
//
// Voices en/es/fr/it are for training and validation; ru is held out for evaluation only
// (is_evaluation_voice(), make_training_stream() enforce it).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace masa::speech {

struct CorpusError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct CorpusOptions {
  std::filesystem::path sounds_root = "/usr/share/asterisk/sounds";
  std::filesystem::path cache_dir;  // empty = $XDG_CACHE_HOME/masa or ~/.cache/masa
  std::string ffmpeg = "ffmpeg";    // decoder program (looked up in PATH)
};

// The corpus' sample rate: every prompt is stored at 16 kHz.
inline constexpr int kCorpusRate = 16000;
// Every prompt is scaled to this active speech level (dB re full scale RMS, P.56-like).
inline constexpr double kActiveLevelDb = -26.0;

// The five voices the packages provide, in this order.
const std::vector<std::string>& known_voices();
// True for the held-out voice (ru): never train or validate on it.
bool is_evaluation_voice(std::string_view voice);
// The Debian package that provides a voice, e.g. "asterisk-core-sounds-ru-g722".
std::string package_for_voice(std::string_view voice);

// Which prompts of a voice a stream draws from. Each voice's prompts are split by a hash of
// their name (about 10 % validation), so the split is stable however the corpus is used.
enum class PromptSubset { all, train, validation };

struct PromptInfo {
  std::string name;           // path relative to the voice folder, e.g. "digits/7.g722"
  std::filesystem::path file;  // the .g722 file
  double duration_s = 0.0;    // after trimming
  bool validation = false;    // in the validation part of the split
  std::vector<std::pair<double, double>> activity;  // [t0, t1] s of speech inside the prompt
};

// Counters that let callers (and tests) see what work a corpus object did.
struct CorpusStats {
  int decoder_runs = 0;     // ffmpeg processes started
  int prompts_decoded = 0;  // .g722 files decoded
  int cache_loads = 0;      // voices read from a valid cache file
  int cache_writes = 0;     // cache files (re)built
};

class SpeechCorpus {
 public:
  // Finds the installed voices (cheap: no decoding). Throws CorpusError when none is
  // installed under sounds_root, naming the apt packages to install.
  explicit SpeechCorpus(CorpusOptions = {});
  ~SpeechCorpus();
  SpeechCorpus(SpeechCorpus&&) noexcept;
  SpeechCorpus& operator=(SpeechCorpus&&) noexcept;
  SpeechCorpus(const SpeechCorpus&) = delete;
  SpeechCorpus& operator=(const SpeechCorpus&) = delete;

  std::vector<std::string> voices() const;             // the installed ones among known_voices()
  std::vector<std::string> training_voices() const;    // installed, not for evaluation
  std::vector<std::string> evaluation_voices() const;  // installed, held out (ru)
  const std::filesystem::path& cache_dir() const;

  // Mono stream of exactly llround(duration_s * sample_rate) samples: random prompts (seeded,
  // deterministic) separated by pauses drawn uniformly from [min_pause_s, max_pause_s]; the
  // first prompt starts after a pause drawn from [0, max_pause_s].
  std::vector<float> speech_stream(const std::string& voice, double duration_s, int sample_rate, uint64_t seed,
                                   double min_pause_s = 0.2, double max_pause_s = 0.8) const;
  struct Stream {
    std::vector<float> samples;
    std::vector<std::pair<double, double>> activity;  // [t0, t1] s of speech, sorted, disjoint
  };
  Stream make_stream(const std::string& voice, double duration_s, int sample_rate, uint64_t seed,
                     double min_pause_s = 0.2, double max_pause_s = 0.8) const;
  // Same, drawing only from one part of the prompt split.
  Stream make_stream(const std::string& voice, double duration_s, int sample_rate, uint64_t seed, PromptSubset subset,
                     double min_pause_s = 0.2, double max_pause_s = 0.8) const;
  // For trainers: throws CorpusError if voice is an evaluation voice; subset must be train
  // or validation.
  Stream make_training_stream(const std::string& voice, double duration_s, int sample_rate, uint64_t seed,
                              PromptSubset subset, double min_pause_s = 0.2, double max_pause_s = 0.8) const;

  // The .g722 files a voice uses (sorted; tones, beeps and the silence/ folder left out).
  std::vector<std::filesystem::path> prompt_files(const std::string& voice) const;
  // Per prompt: name, trimmed duration, split, activity (decodes or loads the voice's cache).
  std::vector<PromptInfo> prompts(const std::string& voice) const;
  // One prompt, trimmed and level-normalised, at 16 kHz.
  std::vector<float> load_prompt(const std::string& voice, size_t index) const;
  // Hours of trimmed speech of a voice (all prompts).
  double total_hours(const std::string& voice) const;
  // Decodes or loads the voice's cache now (otherwise done on first use).
  void prepare(const std::string& voice) const;

  CorpusStats stats() const;

  // Decodes one .g722 file as it is (no trimming or scaling), at 16 kHz.
  static std::vector<float> decode_file(const std::filesystem::path& file, const std::string& ffmpeg = "ffmpeg");

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace masa::speech
