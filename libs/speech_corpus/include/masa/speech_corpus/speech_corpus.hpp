#pragma once
// Speech from every real wideband recording Debian packages, one voice per talker folder:
//  - asterisk-core-sounds-{en,es,fr,it,ru}-g722: telephone prompts (16 kHz G.722, decoded with
//    the ffmpeg command), voices "en", "es", "fr", "it", "ru", each found by its own folder
//    (en_US_f_Allison, ...), never through the language links that only the recommended
//    asterisk-core-sounds-LANG packages create;
//  - klettres-data: spoken letters and syllables, one talker per language folder, voices
//    "klettres-LANG" (44.1 kHz Ogg Vorbis, read with libsndfile);
//  - ktuberling-data: spoken words, voices "ktuberling-LANG" (Ogg, WAV or Opus).
// Folders recorded below 16 kHz (narrowband telephone copies) and folders whose files repeat an
// earlier folder's (sr@latin beside sr) are left out. Each prompt is decoded once, trimmed of
// leading/trailing silence, normalised to one active speech level, and cached per voice; streams
// are prompts concatenated with natural pauses.
//
// Held out: every Russian recording (the asterisk ru voice is the evaluation talker; klettres-ru
// and ktuberling-ru are never trained on either) and one validation talker (kValidationVoice),
// which only validation streams use. make_training_stream() enforces both.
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
  std::filesystem::path sounds_root = "/usr/share/asterisk/sounds";  // asterisk voices
  std::filesystem::path klettres_root = "/usr/share/klettres";        // empty: none
  std::filesystem::path ktuberling_root = "/usr/share/ktuberling/sounds";  // empty: none
  std::filesystem::path cache_dir;  // empty = $XDG_CACHE_HOME/masa or ~/.cache/masa
  std::string ffmpeg = "ffmpeg";    // decoder program (looked up in PATH)
};

// The corpus' sample rate: every prompt is stored at 16 kHz.
inline constexpr int kCorpusRate = 16000;
// Every prompt is scaled to this active speech level (dB re full scale RMS, P.56-like).
inline constexpr double kActiveLevelDb = -26.0;

// The five asterisk voices, in this order (the other packages' voices are found by folder).
const std::vector<std::string>& known_voices();
// True for the evaluation talker (ru).
bool is_evaluation_voice(std::string_view voice);
// The talker held out for validation: training streams never use it.
inline constexpr const char* kValidationVoice = "klettres-es";
bool is_validation_voice(std::string_view voice);
// True for every voice that training must not see: Russian ones (any package) and the
// validation talker.
bool is_held_out_voice(std::string_view voice);
// The Debian package that provides a voice, e.g. "asterisk-core-sounds-ru-g722", "klettres-data".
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

  std::vector<std::string> voices() const;             // every installed voice (asterisk ones first)
  std::vector<std::string> training_voices() const;    // installed, not held out
  std::vector<std::string> evaluation_voices() const;  // installed evaluation talker (ru)
  std::vector<std::string> validation_voices() const;  // installed validation talker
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
  // For trainers: throws CorpusError if voice is held out (Russian, or the validation talker with
  // subset train); subset must be train or validation. The validation talker's validation
  // subset is all its prompts.
  Stream make_training_stream(const std::string& voice, double duration_s, int sample_rate, uint64_t seed,
                              PromptSubset subset, double min_pause_s = 0.2, double max_pause_s = 0.8) const;

  // The files a voice uses (sorted; tones, beeps and the silence/ folder left out).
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

  // Decodes one file as it is (no trimming or scaling), at 16 kHz: .g722 through ffmpeg, other
  // formats through libsndfile (resampled).
  static std::vector<float> decode_file(const std::filesystem::path& file, const std::string& ffmpeg = "ffmpeg");

  struct Impl;  // opaque: defined in the .cpp only

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace masa::speech
