#include "masa/speech_corpus/speech_corpus.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <random>

#include "masa/audio_io/wav_file.hpp"
#include "masa/dsp/resampler.hpp"
#include "masa/speech_corpus/prompt_processing.hpp"
#include "masa/subprocess/subprocess.hpp"

namespace masa::speech {

namespace fs = std::filesystem;

namespace {

// Bump when the decoding or the prompt processing changes: every cache is then rebuilt.
constexpr uint32_t kCacheFormat = 2;
constexpr char kCacheMagic[8] = {'M', 'A', 'S', 'A', 'S', 'P', 'C', '1'};
// Inputs per ffmpeg process: each input gets its own decoder (G.722 is ADPCM, so decoding the
// files as one byte stream would carry the predictor state across prompts).
constexpr size_t kDecodeBatch = 64;

uint64_t fnv1a(const void* data, size_t n, uint64_t h = 1469598103934665603ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}
uint64_t fnv1a(std::string_view s, uint64_t h = 1469598103934665603ull) { return fnv1a(s.data(), s.size(), h); }

uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// Portable draws (std::uniform_*_distribution differ between standard libraries).
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
size_t uniform_index(std::mt19937_64& rng, size_t n) { return static_cast<size_t>(uniform01(rng) * static_cast<double>(n)) % n; }

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s.append(i ? ", " : "").append(v[i]);
  return s.empty() ? "(none)" : s;
}

// Recordings that are not speech.
bool excluded_prompt(const std::string& rel) {
  if (rel.rfind("silence/", 0) == 0) return true;
  static const std::array<const char*, 5> kNonSpeech = {"beep.g722", "beeperr.g722", "ascending-2tone.g722",
                                                         "descending-2tone.g722", "tt-monkeys.g722"};
  for (const char* n : kNonSpeech) {
    if (rel == n) return true;
  }
  return false;
}

bool validation_prompt(const std::string& name) { return splitmix64(fnv1a(name)) % 10 == 0; }

fs::path default_cache_dir() {
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x != nullptr && *x != '\0') return fs::path(x) / "masa";
  if (const char* h = std::getenv("HOME"); h != nullptr && *h != '\0') return fs::path(h) / ".cache" / "masa";
  return fs::temp_directory_path() / "masa-cache";
}

// Runs a decoder that writes raw float32 samples on stdout; its stderr's tail is quoted when it fails.
std::vector<float> run_decoder(const std::vector<std::string>& argv, const std::string& what) {
  const subprocess::RunResult r = subprocess::run(argv);
  if (!r.started) {
    throw CorpusError("speech corpus: cannot run '" + argv[0] + "' (" + r.error +
                      "): install the Debian package ffmpeg (apt-get install ffmpeg)");
  }
  if (!r.ok()) {
    std::string tail = r.err;
    if (tail.size() > 600) tail = "..." + tail.substr(tail.size() - 600);
    throw CorpusError("speech corpus: '" + argv[0] + "' failed decoding " + what + " (" + r.describe() + "): " + tail);
  }
  std::vector<float> out(r.out.size() / sizeof(float));
  std::memcpy(out.data(), r.out.data(), out.size() * sizeof(float));
  return out;
}

// Decodes files with one decoder each; returns their samples one after another. G.722 at
// 64 kbit/s gives exactly two 16 kHz samples per byte, which the caller checks.
std::vector<float> decode_batch(const std::vector<fs::path>& files, const std::string& ffmpeg) {
  std::vector<std::string> argv = {ffmpeg, "-nostdin", "-hide_banner", "-loglevel", "error"};
  std::string graph;
  for (size_t i = 0; i < files.size(); ++i) {
    argv.insert(argv.end(), {"-f", "g722", "-i", "file:" + files[i].string()});
    graph.append("[").append(std::to_string(i)).append(":a]");
  }
  graph += "concat=n=" + std::to_string(files.size()) + ":v=0:a=1";
  argv.insert(argv.end(), {"-filter_complex", graph, "-f", "f32le", "-ar", "16000", "-ac", "1", "-"});
  return run_decoder(argv, files.size() == 1 ? files[0].string() : files[0].parent_path().string() + " (" +
                                                                        std::to_string(files.size()) + " files)");
}

// A non-G.722 recording (Ogg Vorbis, Opus, WAV) through libsndfile: the first channel, at 16 kHz.
std::vector<float> decode_sndfile(const fs::path& file) {
  try {
    const audio_io::AudioData a = audio_io::read_audio(file);
    std::vector<float> mono = a.channels == 1 ? a.samples : a.channel(0);
    if (a.sample_rate == kCorpusRate) return mono;
    return dsp::resample(mono, a.sample_rate, kCorpusRate);
  } catch (const audio_io::AudioFileError& e) {
    throw CorpusError(std::string("speech corpus: ") + e.what());
  }
}

struct PromptRecord {
  std::string name;
  uint64_t offset = 0;  // into VoiceData::samples
  uint64_t length = 0;
  std::vector<std::pair<uint64_t, uint64_t>> segments;  // active [a, b) samples within the prompt
};

struct VoiceData {
  std::vector<float> samples;  // every prompt, trimmed and normalised, back to back
  std::vector<PromptRecord> prompts;
};

template <typename T>
void put(std::string& s, const T& v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

class Reader {
 public:
  explicit Reader(std::istream& in) : in_(in) {}
  template <typename T>
  T get() {
    T v{};
    in_.read(reinterpret_cast<char*>(&v), sizeof(T));
    if (!in_) throw std::runtime_error("truncated");
    return v;
  }
  std::string str(size_t n) {
    std::string r(n, '\0');
    in_.read(r.data(), static_cast<std::streamsize>(n));
    if (!in_) throw std::runtime_error("truncated");
    return r;
  }

 private:
  std::istream& in_;
};

}  // namespace

const std::vector<std::string>& known_voices() {
  static const std::vector<std::string> v = {"en", "es", "fr", "it", "ru"};
  return v;
}

bool is_evaluation_voice(std::string_view voice) { return voice == "ru"; }

bool is_validation_voice(std::string_view voice) { return voice == kValidationVoice; }

namespace {
constexpr std::string_view kKlettres = "klettres-";
constexpr std::string_view kKtuberling = "ktuberling-";
bool starts_with(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }
// The language of a voice: "ru" for ru, klettres-ru, ktuberling-ru.
std::string_view language_of(std::string_view voice) {
  if (starts_with(voice, kKlettres)) return voice.substr(kKlettres.size());
  if (starts_with(voice, kKtuberling)) return voice.substr(kKtuberling.size());
  return voice;
}
}  // namespace

bool is_held_out_voice(std::string_view voice) {
  const std::string_view lang = language_of(voice);
  return lang == "ru" || starts_with(lang, "ru_") || is_validation_voice(voice);
}

std::string package_for_voice(std::string_view voice) {
  if (starts_with(voice, kKlettres)) return "klettres-data";
  if (starts_with(voice, kKtuberling)) return "ktuberling-data";
  return "asterisk-core-sounds-" + std::string(voice) + "-g722";
}

struct SpeechCorpus::Impl {
  struct Voice {
    std::string name;
    fs::path dir;
    bool g722 = true;  // else decoded by libsndfile
    std::vector<fs::path> files;      // sorted, excluded ones removed
    std::vector<std::string> names;   // relative to dir
    std::vector<uintmax_t> sizes;
    uint64_t source_hash = 0;
    std::unique_ptr<std::mutex> mutex = std::make_unique<std::mutex>();
    mutable std::unique_ptr<VoiceData> data;  // set on first use
  };

  CorpusOptions options;
  std::vector<Voice> voices;
  mutable std::mutex stats_mutex;
  mutable CorpusStats stats;

  const Voice& voice(const std::string& name) const {
    for (const auto& v : voices) {
      if (v.name == name) return v;
    }
    std::vector<std::string> installed;
    for (const auto& v : voices) installed.push_back(v.name);
    const auto& known = known_voices();
    if (std::find(known.begin(), known.end(), name) != known.end() || starts_with(name, kKlettres) ||
        starts_with(name, kKtuberling)) {
      throw CorpusError("speech corpus: voice '" + name + "' is not installed (Debian package " +
                        package_for_voice(name) + ": apt-get install " + package_for_voice(name) +
                        "); installed voices: " + join(installed));
    }
    throw CorpusError("speech corpus: unknown voice '" + name + "'; installed voices: " + join(installed));
  }

  fs::path cache_file(const Voice& v) const {
    std::error_code ec;
    fs::path canon = fs::weakly_canonical(v.dir, ec);
    if (ec) canon = v.dir;
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a(canon.string())));
    return options.cache_dir / ("speech-" + v.name + "-" + std::string(hex, 8) + ".bin");
  }

  const VoiceData& data(const Voice& v) const {
    std::lock_guard<std::mutex> lock(*v.mutex);
    if (!v.data) {
      auto d = load_cache(v);
      if (!d) d = build(v);
      v.data = std::move(d);
    }
    return *v.data;
  }

  std::unique_ptr<VoiceData> load_cache(const Voice& v) const {
    std::ifstream f(cache_file(v), std::ios::binary);
    if (!f) return nullptr;
    f.seekg(0, std::ios::end);
    const auto file_size = static_cast<uint64_t>(f.tellg());
    f.seekg(0);
    Reader r(f);
    try {
      if (r.str(8) != std::string(kCacheMagic, 8)) return nullptr;
      if (r.get<uint32_t>() != kCacheFormat) return nullptr;
      if (r.get<uint64_t>() != v.source_hash) return nullptr;  // the package changed: rebuild
      const auto n_prompts = r.get<uint32_t>();
      const auto total = r.get<uint64_t>();
      if (n_prompts > 1000000 || total > file_size / sizeof(float)) return nullptr;
      auto d = std::make_unique<VoiceData>();
      d->prompts.resize(n_prompts);
      for (auto& p : d->prompts) {
        const auto name_len = r.get<uint32_t>();
        if (name_len > 4096) return nullptr;
        p.name = r.str(name_len);
        p.offset = r.get<uint64_t>();
        p.length = r.get<uint64_t>();
        const auto n_seg = r.get<uint32_t>();
        if (n_seg > 100000) return nullptr;
        for (uint32_t k = 0; k < n_seg; ++k) {
          const auto a = r.get<uint64_t>();
          const auto b = r.get<uint64_t>();
          p.segments.emplace_back(a, b);
        }
        if (p.offset + p.length > total) return nullptr;
      }
      const auto pos = static_cast<uint64_t>(f.tellg());
      if (file_size - pos != total * sizeof(float)) return nullptr;
      d->samples.resize(total);
      f.read(reinterpret_cast<char*>(d->samples.data()), static_cast<std::streamsize>(total * sizeof(float)));
      if (!f) return nullptr;
      std::lock_guard<std::mutex> lock(stats_mutex);
      ++stats.cache_loads;
      return d;
    } catch (const std::exception&) {
      return nullptr;  // truncated or foreign file: rebuild
    }
  }

  // Trims and normalises one decoded prompt and appends it (a prompt without speech is dropped).
  static void add_prompt(VoiceData& d, const std::string& name, std::span<const float> pcm) {
    const ProcessedPrompt pp = process_prompt(pcm, kCorpusRate);
    if (pp.samples.empty()) return;
    PromptRecord rec;
    rec.name = name;
    rec.offset = d.samples.size();
    rec.length = pp.samples.size();
    rec.segments = pp.segments;
    d.samples.insert(d.samples.end(), pp.samples.begin(), pp.samples.end());
    d.prompts.push_back(std::move(rec));
  }

  std::unique_ptr<VoiceData> build(const Voice& v) const {
    auto d = std::make_unique<VoiceData>();
    if (!v.g722) {
      for (size_t i = 0; i < v.files.size(); ++i) {
        const std::vector<float> pcm = decode_sndfile(v.files[i]);
        {
          std::lock_guard<std::mutex> lock(stats_mutex);
          stats.prompts_decoded += 1;
        }
        add_prompt(*d, v.names[i], pcm);
      }
      write_cache(v, *d);
      return d;
    }
    for (size_t start = 0; start < v.files.size(); start += kDecodeBatch) {
      const size_t end = std::min(v.files.size(), start + kDecodeBatch);
      const std::vector<fs::path> batch(v.files.begin() + static_cast<ptrdiff_t>(start),
                                        v.files.begin() + static_cast<ptrdiff_t>(end));
      const std::vector<float> pcm = decode_batch(batch, options.ffmpeg);
      {
        std::lock_guard<std::mutex> lock(stats_mutex);
        ++stats.decoder_runs;
        stats.prompts_decoded += static_cast<int>(batch.size());
      }
      uintmax_t expected = 0;
      for (size_t i = start; i < end; ++i) expected += 2 * v.sizes[i];
      if (pcm.size() != expected) {
        throw CorpusError("speech corpus: ffmpeg gave " + std::to_string(pcm.size()) + " samples for " +
                          v.dir.string() + " files " + v.names[start] + ".." + v.names[end - 1] + ", expected " +
                          std::to_string(expected) + " (2 per G.722 byte)");
      }
      size_t pos = 0;
      for (size_t i = start; i < end; ++i) {
        const size_t n = static_cast<size_t>(2 * v.sizes[i]);
        add_prompt(*d, v.names[i], std::span<const float>(pcm.data() + pos, n));
        pos += n;
      }
    }
    write_cache(v, *d);
    return d;
  }

  void write_cache(const Voice& v, const VoiceData& d) const {
    std::string s(kCacheMagic, 8);
    put(s, kCacheFormat);
    put(s, v.source_hash);
    put(s, static_cast<uint32_t>(d.prompts.size()));
    put(s, static_cast<uint64_t>(d.samples.size()));
    for (const auto& p : d.prompts) {
      put(s, static_cast<uint32_t>(p.name.size()));
      s += p.name;
      put(s, p.offset);
      put(s, p.length);
      put(s, static_cast<uint32_t>(p.segments.size()));
      for (const auto& [a, b] : p.segments) {
        put(s, a);
        put(s, b);
      }
    }
    std::error_code ec;
    fs::create_directories(options.cache_dir, ec);
    const fs::path final_path = cache_file(v);
    // Unique temp name + rename: concurrent builders never see a half-written cache.
    const fs::path tmp = final_path.string() + ".tmp-" + std::to_string(getpid()) + "-" +
                         std::to_string(reinterpret_cast<uintptr_t>(&d) & 0xffffff);
    {
      std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
      if (!f) return;  // unwritable cache dir: keep working from memory
      f.write(s.data(), static_cast<std::streamsize>(s.size()));
      f.write(reinterpret_cast<const char*>(d.samples.data()),
              static_cast<std::streamsize>(d.samples.size() * sizeof(float)));
      f.close();
      if (!f) {
        fs::remove(tmp, ec);
        return;
      }
    }
    fs::rename(tmp, final_path, ec);
    if (ec) {
      fs::remove(tmp, ec);
      return;
    }
    std::lock_guard<std::mutex> lock(stats_mutex);
    ++stats.cache_writes;
  }
};

namespace {

// The asterisk voice's own folder, e.g. ru_RU_f_IvrvoiceRU for ru (the language link "ru" exists
// only with the recommended package asterisk-core-sounds-ru, so it is never used).
fs::path find_asterisk_dir(const fs::path& root, const std::string& voice) {
  std::error_code ec;
  std::vector<fs::path> candidates;
  for (fs::directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (n.rfind(voice + "_", 0) == 0 && it->is_directory(ec) && !it->is_symlink(ec)) candidates.push_back(it->path());
  }
  std::sort(candidates.begin(), candidates.end());
  return candidates.empty() ? fs::path() : candidates.back();
}

bool audio_extension(const fs::path& p, bool g722) {
  const std::string e = p.extension().string();
  return g722 ? e == ".g722" : (e == ".ogg" || e == ".wav" || e == ".opus" || e == ".flac");
}

// Lists a voice folder's recordings (sorted, non-speech left out) with sizes, and hashes what the
// cache depends on.
bool scan_voice(SpeechCorpus::Impl::Voice& v) {
  std::error_code ec;
  std::vector<std::pair<std::string, fs::path>> found;
  const auto opts = fs::directory_options::follow_directory_symlink | fs::directory_options::skip_permission_denied;
  for (fs::recursive_directory_iterator it(v.dir, opts, ec), end; !ec && it != end; it.increment(ec)) {
    if (!audio_extension(it->path(), v.g722) || !it->is_regular_file(ec)) continue;
    const std::string rel = it->path().lexically_relative(v.dir).generic_string();
    if (!excluded_prompt(rel)) found.emplace_back(rel, it->path());
  }
  std::sort(found.begin(), found.end());
  uint64_t h = fnv1a(&kCacheFormat, sizeof kCacheFormat);
  const uint32_t pv = kPromptProcessingVersion;
  h = fnv1a(&pv, sizeof pv, h);
  for (const auto& [rel, path] : found) {
    const uintmax_t size = fs::file_size(path, ec);
    if (ec || size == 0) continue;
    const auto mtime = fs::last_write_time(path, ec).time_since_epoch().count();
    h = fnv1a(rel, h);
    h = fnv1a(&size, sizeof size, h);
    h = fnv1a(&mtime, sizeof mtime, h);
    v.names.push_back(rel);
    v.files.push_back(path);
    v.sizes.push_back(size);
  }
  v.source_hash = h;
  return !v.files.empty();
}

// Wideband: the folder's first recording is at 16 kHz or more (folders of one package share a
// format). Unreadable files count as narrowband, so the folder is skipped, not fatal.
bool wideband(const SpeechCorpus::Impl::Voice& v) {
  try {
    return audio_io::read_audio_info(v.files.front()).sample_rate >= kCorpusRate;
  } catch (const audio_io::AudioFileError&) {
    return false;
  }
}

// True when every (name, size) of v is also in u: a copy of the same recordings under another
// folder name (ktuberling's sr@latin beside sr).
bool repeats(const SpeechCorpus::Impl::Voice& v, const SpeechCorpus::Impl::Voice& u) {
  for (size_t i = 0; i < v.names.size(); ++i) {
    const auto it = std::lower_bound(u.names.begin(), u.names.end(), v.names[i]);
    if (it == u.names.end() || *it != v.names[i]) return false;
    if (u.sizes[static_cast<size_t>(it - u.names.begin())] != v.sizes[i]) return false;
  }
  return true;
}

}  // namespace

SpeechCorpus::SpeechCorpus(CorpusOptions options) : impl_(std::make_unique<Impl>()) {
  if (options.cache_dir.empty()) options.cache_dir = default_cache_dir();
  impl_->options = options;
  std::error_code ec;
  auto& voices = impl_->voices;
  if (fs::is_directory(options.sounds_root, ec)) {
    for (const auto& name : known_voices()) {
      Impl::Voice v;
      v.name = name;
      v.dir = find_asterisk_dir(options.sounds_root, name);
      if (!v.dir.empty() && scan_voice(v)) voices.push_back(std::move(v));
    }
  }
  // One talker per language folder of klettres-data and ktuberling-data.
  for (const auto& [root, prefix] : {std::pair{options.klettres_root, kKlettres}, std::pair{options.ktuberling_root, kKtuberling}}) {
    if (root.empty() || !fs::is_directory(root, ec)) continue;
    std::vector<fs::path> dirs;
    for (fs::directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
      if (it->is_directory(ec)) dirs.push_back(it->path());
    }
    std::sort(dirs.begin(), dirs.end());
    for (const auto& dir : dirs) {
      Impl::Voice v;
      v.name = std::string(prefix) + dir.filename().string();
      v.dir = dir;
      v.g722 = false;
      if (!scan_voice(v) || !wideband(v)) continue;
      const bool copy = std::any_of(voices.begin(), voices.end(), [&](const Impl::Voice& u) { return !u.g722 && repeats(v, u); });
      if (!copy) voices.push_back(std::move(v));
    }
  }
  if (voices.empty()) {
    std::string pkgs;
    for (const auto& n : known_voices()) pkgs.append(" ").append(package_for_voice(n));
    pkgs += " klettres-data ktuberling-data";
    throw CorpusError("speech corpus: no voices found under " + options.sounds_root.string() +
                      " (expected LANG_*/ folders of .g722 prompts for en, es, fr, it, ru), " +
                      options.klettres_root.string() + " or " + options.ktuberling_root.string() +
                      ": install the Debian packages:" + pkgs + " (apt-get install" + pkgs + ")");
  }
}

SpeechCorpus::~SpeechCorpus() = default;
SpeechCorpus::SpeechCorpus(SpeechCorpus&&) noexcept = default;
SpeechCorpus& SpeechCorpus::operator=(SpeechCorpus&&) noexcept = default;

std::vector<std::string> SpeechCorpus::voices() const {
  std::vector<std::string> out;
  for (const auto& v : impl_->voices) out.push_back(v.name);
  return out;
}

std::vector<std::string> SpeechCorpus::training_voices() const {
  std::vector<std::string> out;
  for (const auto& v : impl_->voices) {
    if (!is_held_out_voice(v.name)) out.push_back(v.name);
  }
  return out;
}

std::vector<std::string> SpeechCorpus::validation_voices() const {
  std::vector<std::string> out;
  for (const auto& v : impl_->voices) {
    if (is_validation_voice(v.name)) out.push_back(v.name);
  }
  return out;
}

std::vector<std::string> SpeechCorpus::evaluation_voices() const {
  std::vector<std::string> out;
  for (const auto& v : impl_->voices) {
    if (is_evaluation_voice(v.name)) out.push_back(v.name);
  }
  return out;
}

const fs::path& SpeechCorpus::cache_dir() const { return impl_->options.cache_dir; }

std::vector<float> SpeechCorpus::speech_stream(const std::string& voice, double duration_s, int sample_rate,
                                               uint64_t seed, double min_pause_s, double max_pause_s) const {
  return make_stream(voice, duration_s, sample_rate, seed, PromptSubset::all, min_pause_s, max_pause_s).samples;
}

SpeechCorpus::Stream SpeechCorpus::make_stream(const std::string& voice, double duration_s, int sample_rate,
                                               uint64_t seed, double min_pause_s, double max_pause_s) const {
  return make_stream(voice, duration_s, sample_rate, seed, PromptSubset::all, min_pause_s, max_pause_s);
}

SpeechCorpus::Stream SpeechCorpus::make_training_stream(const std::string& voice, double duration_s,
                                                        int sample_rate, uint64_t seed, PromptSubset subset,
                                                        double min_pause_s, double max_pause_s) const {
  if (is_held_out_voice(voice) && !(is_validation_voice(voice) && subset == PromptSubset::validation)) {
    throw CorpusError("speech corpus: voice '" + voice + "' is held out for " +
                      (is_validation_voice(voice) ? "validation" : "evaluation") +
                      "; train and validate on: " + join(training_voices()));
  }
  if (subset == PromptSubset::all) {
    throw CorpusError("speech corpus: make_training_stream needs subset train or validation, not all");
  }
  return make_stream(voice, duration_s, sample_rate, seed, subset, min_pause_s, max_pause_s);
}

SpeechCorpus::Stream SpeechCorpus::make_stream(const std::string& voice, double duration_s, int sample_rate,
                                               uint64_t seed, PromptSubset subset, double min_pause_s,
                                               double max_pause_s) const {
  const auto& v = impl_->voice(voice);
  if (!std::isfinite(duration_s) || duration_s < 0) {
    throw CorpusError("speech corpus: duration_s must be a finite number >= 0, got " + std::to_string(duration_s));
  }
  if (sample_rate < 1000 || sample_rate > 768000) {
    throw CorpusError("speech corpus: sample_rate must be in [1000, 768000] Hz, got " + std::to_string(sample_rate));
  }
  if (!(min_pause_s >= 0) || !(max_pause_s >= min_pause_s) || !std::isfinite(max_pause_s)) {
    throw CorpusError("speech corpus: pauses must satisfy 0 <= min_pause_s <= max_pause_s, got " +
                      std::to_string(min_pause_s) + " and " + std::to_string(max_pause_s));
  }
  const VoiceData& d = impl_->data(v);
  std::vector<size_t> pool;
  for (size_t i = 0; i < d.prompts.size(); ++i) {
    const bool val = validation_prompt(d.prompts[i].name) || is_validation_voice(voice);
    if (subset == PromptSubset::all || (subset == PromptSubset::validation) == val) pool.push_back(i);
  }
  if (pool.empty()) throw CorpusError("speech corpus: voice '" + voice + "' has no prompts in the requested subset");

  const auto n_out = static_cast<size_t>(std::llround(duration_s * sample_rate));
  const double ratio = static_cast<double>(kCorpusRate) / sample_rate;
  // Enough 16 kHz samples that the resampled stream covers n_out.
  const auto n16 = static_cast<size_t>(std::ceil(static_cast<double>(n_out) * ratio)) + (sample_rate == kCorpusRate ? 0 : 2);
  std::vector<float> s16(n16, 0.0f);
  std::vector<std::pair<double, double>> activity;

  std::mt19937_64 rng(splitmix64(seed ^ fnv1a(voice)));
  const double rate = kCorpusRate;
  auto t = static_cast<size_t>(std::llround(uniform01(rng) * max_pause_s * rate));
  size_t prev = pool.size();
  while (t < n16) {
    size_t k = uniform_index(rng, pool.size());
    if (k == prev && pool.size() > 1) k = (k + 1 + uniform_index(rng, pool.size() - 1)) % pool.size();
    prev = k;
    const PromptRecord& p = d.prompts[pool[k]];
    const size_t n = std::min<size_t>(static_cast<size_t>(p.length), n16 - t);
    std::copy_n(d.samples.begin() + static_cast<ptrdiff_t>(p.offset), n, s16.begin() + static_cast<ptrdiff_t>(t));
    for (const auto& [a, b] : p.segments) {
      if (a >= n) break;
      activity.emplace_back(static_cast<double>(t + a) / rate, static_cast<double>(t + std::min<uint64_t>(b, n)) / rate);
    }
    const double pause = min_pause_s + (max_pause_s - min_pause_s) * uniform01(rng);
    t += static_cast<size_t>(p.length) + static_cast<size_t>(std::llround(pause * rate));
  }

  Stream out;
  if (sample_rate == kCorpusRate) {
    out.samples = std::move(s16);
  } else {
    out.samples = dsp::resample(s16, kCorpusRate, sample_rate);
  }
  out.samples.resize(n_out, 0.0f);
  for (auto [a, b] : activity) {
    b = std::min(b, duration_s);
    if (b <= a) continue;
    if (!out.activity.empty() && a <= out.activity.back().second) {
      out.activity.back().second = std::max(out.activity.back().second, b);
    } else {
      out.activity.emplace_back(a, b);
    }
  }
  return out;
}

std::vector<fs::path> SpeechCorpus::prompt_files(const std::string& voice) const { return impl_->voice(voice).files; }

std::vector<PromptInfo> SpeechCorpus::prompts(const std::string& voice) const {
  const auto& v = impl_->voice(voice);
  const VoiceData& d = impl_->data(v);
  std::vector<PromptInfo> out;
  for (const auto& p : d.prompts) {
    PromptInfo info;
    info.name = p.name;
    info.file = v.dir / p.name;
    info.duration_s = static_cast<double>(p.length) / kCorpusRate;
    info.validation = validation_prompt(p.name) || is_validation_voice(voice);
    for (const auto& [a, b] : p.segments) {
      info.activity.emplace_back(static_cast<double>(a) / kCorpusRate, static_cast<double>(b) / kCorpusRate);
    }
    out.push_back(std::move(info));
  }
  return out;
}

std::vector<float> SpeechCorpus::load_prompt(const std::string& voice, size_t index) const {
  const VoiceData& d = impl_->data(impl_->voice(voice));
  if (index >= d.prompts.size()) {
    throw CorpusError("speech corpus: prompt index " + std::to_string(index) + " out of range; voice '" + voice +
                      "' has " + std::to_string(d.prompts.size()) + " prompts");
  }
  const auto& p = d.prompts[index];
  const auto first = d.samples.begin() + static_cast<ptrdiff_t>(p.offset);
  return {first, first + static_cast<ptrdiff_t>(p.length)};
}

double SpeechCorpus::total_hours(const std::string& voice) const {
  const VoiceData& d = impl_->data(impl_->voice(voice));
  return static_cast<double>(d.samples.size()) / kCorpusRate / 3600.0;
}

void SpeechCorpus::prepare(const std::string& voice) const { impl_->data(impl_->voice(voice)); }

CorpusStats SpeechCorpus::stats() const {
  std::lock_guard<std::mutex> lock(impl_->stats_mutex);
  return impl_->stats;
}

std::vector<float> SpeechCorpus::decode_file(const fs::path& file, const std::string& ffmpeg) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw CorpusError("speech corpus: " + file.string() + ": no such file");
  if (file.extension() != ".g722") return decode_sndfile(file);
  return decode_batch({file}, ffmpeg);
}

}  // namespace masa::speech
