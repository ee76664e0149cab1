// The offline input read block by block: at 48 kHz the blocks are the file's samples exactly;
// at another rate the conversion matches the whole-signal converter and has its exact length;
// bad samples are errors with their position however far into the file; and reading allocates
// nothing after opening, so memory does not grow with the recording.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

#include "allocation_counter.hpp"
#include "masa/audio_io/wav_file.hpp"
#include "masa/dsp/resampler.hpp"
#include "masa/runtime/offline_input.hpp"
#include "masa/runtime/time.hpp"

namespace fs = std::filesystem;
using masa::audio_io::AudioData;

namespace {

fs::path write_tone(const std::string& name, int rate, int channels, double seconds, float nan_at_s = -1) {
  AudioData a;
  a.sample_rate = rate;
  a.channels = channels;
  const auto frames = static_cast<size_t>(std::llround(seconds * rate));
  a.samples.resize(frames * static_cast<size_t>(channels));
  for (size_t f = 0; f < frames; ++f)
    for (int c = 0; c < channels; ++c)
      a.samples[f * static_cast<size_t>(channels) + static_cast<size_t>(c)] =
          0.3f * static_cast<float>(std::sin(2.0 * std::numbers::pi * (220.0 + 110.0 * c) * static_cast<double>(f) / rate));
  if (nan_at_s >= 0) a.samples[static_cast<size_t>(std::llround(nan_at_s * rate)) * static_cast<size_t>(channels) + 1] = NAN;
  const fs::path p = fs::path(::testing::TempDir()) / name;
  masa::audio_io::write_wav(p, a);
  return p;
}

// Every block of the input, planar, concatenated.
std::vector<std::vector<float>> read_all(masa::rt::OfflineInput& in) {
  const auto ch = static_cast<size_t>(in.channels());
  std::vector<std::vector<float>> out(ch), block(ch, std::vector<float>(masa::rt::kBlockFrames));
  std::vector<float*> ptrs;
  for (auto& b : block) ptrs.push_back(b.data());
  size_t n;
  int short_blocks = 0;
  while ((n = in.read(ptrs)) > 0) {
    if (n < static_cast<size_t>(masa::rt::kBlockFrames)) ++short_blocks;
    for (size_t c = 0; c < ch; ++c) out[c].insert(out[c].end(), block[c].begin(), block[c].begin() + static_cast<std::ptrdiff_t>(n));
  }
  EXPECT_LE(short_blocks, 1);
  return out;
}

}  // namespace

TEST(OfflineInput, At48kHzTheBlocksAreTheFilesSamples) {
  const auto p = write_tone("oi48.wav", 48000, 3, 2.3);
  const AudioData whole = masa::audio_io::read_audio(p);
  masa::rt::OfflineInput in(p);
  EXPECT_EQ(in.frames(), whole.frames());
  const auto got = read_all(in);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(got[static_cast<size_t>(c)], whole.channel(c)) << "channel " << c;
}

TEST(OfflineInput, OtherRatesAreConvertedLikeTheWholeSignalConverterToTheExactLength) {
  const auto p = write_tone("oi441.wav", 44100, 2, 3.0);
  const AudioData whole = masa::audio_io::read_audio(p);
  std::string notice;
  masa::rt::OfflineInput in(p, [&](const std::string& s) { notice = s; });
  EXPECT_NE(notice.find("sample rate 44100 Hz, resampling to 48000 Hz"), std::string::npos) << notice;
  EXPECT_EQ(in.frames(), 144000);
  const auto got = read_all(in);
  for (int c = 0; c < 2; ++c) {
    const auto ref = masa::dsp::resample(whole.channel(c), 44100, 48000);
    ASSERT_EQ(got[static_cast<size_t>(c)].size(), ref.size());
    double worst = 0;
    for (size_t i = 0; i < ref.size(); ++i) worst = std::max(worst, static_cast<double>(std::abs(got[static_cast<size_t>(c)][i] - ref[i])));
    EXPECT_LT(worst, 1e-4) << "channel " << c;  // same filter, same alignment (the tone is 0.3 peak)
  }
}

TEST(OfflineInput, DownToAnotherOutputRateNoInputFrameIsLost) {
  // 48 → 16 kHz: libsoxr took 1023 of the first 1024 frames when its output was limited, and the
  // 1024th was dropped — every converted stream lagged by a 48-kHz sample (a third of a 16-kHz
  // one). Held back and given again, the blocks equal the whole-signal converter exactly.
  const auto p = write_tone("oi16.wav", 48000, 1, 2.0);
  const AudioData whole = masa::audio_io::read_audio(p);
  masa::rt::OfflineInput in(p, masa::rt::OfflineInput::Options{.output_rate = 16000, .role = "degraded signal"});
  EXPECT_EQ(in.frames(), 32000);
  const auto got = read_all(in);
  EXPECT_EQ(got[0], masa::dsp::resample(whole.channel(0), 48000, 16000));
}

TEST(OfflineInput, TheRoleNamesTheSignalInErrors) {
  const auto p = write_tone("oirole.wav", 48000, 1, 1.0, 0.5f);
  masa::rt::OfflineInput in(p, masa::rt::OfflineInput::Options{.output_rate = 16000, .role = "reference signal"});
  try {
    read_all(in);
    ADD_FAILURE() << "a NaN was read";
  } catch (const masa::audio_io::AudioFileError& e) {
    EXPECT_NE(std::string(e.what()).find("of channel 0 is NaN; the reference signal must be finite"), std::string::npos) << e.what();
  }
}

TEST(OfflineInput, ABadSampleFarIntoTheFileIsReportedWithItsPosition) {
  const auto p = write_tone("oinan.wav", 48000, 3, 6.0, 5.5f);
  masa::rt::OfflineInput in(p);
  try {
    read_all(in);
    ADD_FAILURE() << "a NaN at 5.5 s was read";
  } catch (const masa::audio_io::AudioFileError& e) {
    EXPECT_NE(std::string(e.what()).find("oinan.wav: sample 264000 (t = 5.500000 s) of channel 1 is NaN"), std::string::npos)
        << e.what();
  }
}

// At 48 kHz nothing at all; converting, libsoxr grows its buffers a few times early on (a fixed
// number of times, whatever the length).
TEST(OfflineInput, ReadingAllocatesNothingThatGrowsWithTheRecording) {
  for (int rate : {48000, 32000}) {
    std::vector<long> counts;
    for (double seconds : {4.0, 16.0}) {
      const auto p = write_tone("oialloc" + std::to_string(rate) + ".wav", rate, 3, seconds);
      masa::rt::OfflineInput in(p);
      std::vector<std::vector<float>> block(3, std::vector<float>(masa::rt::kBlockFrames));
      std::vector<float*> ptrs;
      for (auto& b : block) ptrs.push_back(b.data());
      int64_t frames = 0;
      masa::test::start_counting_allocations();
      for (size_t n; (n = in.read(ptrs)) > 0;) frames += static_cast<int64_t>(n);
      counts.push_back(masa::test::stop_counting_allocations());
      EXPECT_EQ(frames, static_cast<int64_t>(seconds * 48000));
    }
    EXPECT_EQ(counts[0], counts[1]) << rate << " Hz";
    if (rate == 48000) {
      EXPECT_EQ(counts[0], 0);
    }
    EXPECT_LE(counts[1], 16) << rate << " Hz";
  }
}
