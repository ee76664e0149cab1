// `masa metrics`: every metric printed, and each bad input named in the error.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_capture.hpp"
#include "masa/audio_io/wav_file.hpp"
#include "masa/dsp/resampler.hpp"
#include "masa/metrics/bss_eval.hpp"
#include "masa/metrics/pesq.hpp"
#include "masa/metrics/si_sdr.hpp"
#include "masa/metrics/stoi.hpp"
#include "signals.hpp"

namespace fs = std::filesystem;
using masa::test::run_masa;

namespace {

class MetricsCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("masa-metrics-cli-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const auto s = masa::metrics::test::speech_like(16000, 2.0, 21);
    const auto y = masa::metrics::test::add_at_snr(s, masa::metrics::test::white_noise(s.size(), 22), 10.0);
    clean.assign(s.begin(), s.end());
    noisy.assign(y.begin(), y.end());
    masa::audio_io::write_wav_mono(dir / "ref.wav", 16000, clean);
    masa::audio_io::write_wav_mono(dir / "deg.wav", 16000, noisy);
    // PESQ's backend is an external program; these tests pin it off unless they test it.
    ::setenv("MASA_PESQ", "off", 1);
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string p(const char* name) const { return (dir / name).string(); }
  fs::path dir;
  std::vector<float> clean, noisy;
};

}  // namespace

TEST_F(MetricsCli, PrintsEveryMetric) {
  const auto r = run_masa({"metrics", "--ref", p("ref.wav"), "--deg", p("deg.wav")});
  ASSERT_EQ(r.rc, 0) << r.err;
  for (const char* key : {"STOI", "ESTOI", "SDR", "SI-SDR", "PESQ"}) EXPECT_NE(r.out.find(key), std::string::npos) << key;
  EXPECT_NE(r.out.find("PESQ       unavailable: disabled (MASA_PESQ=off)"), std::string::npos) << r.out;
}

TEST_F(MetricsCli, JsonMatchesTheLibrary) {
  const auto r = run_masa({"metrics", "--ref", p("ref.wav"), "--deg", p("deg.wav"), "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["stoi"].get<double>(), masa::metrics::stoi(clean, noisy, 16000), 1e-12);
  EXPECT_NEAR(j["estoi"].get<double>(), masa::metrics::estoi(clean, noisy, 16000), 1e-12);
  EXPECT_NEAR(j["sdr_db"].get<double>(), masa::metrics::bss_eval_sdr(clean, noisy).sdr_db, 1e-9);
  EXPECT_NEAR(j["si_sdr_db"].get<double>(), 10.0, 0.1);
  EXPECT_FALSE(j["pesq"]["available"].get<bool>());
  EXPECT_TRUE(j["notices"].empty());
}

TEST_F(MetricsCli, IdenticalFilesGiveInfiniteSiSdrAsNull) {
  const auto r = run_masa({"metrics", "--ref", p("ref.wav"), "--deg", p("ref.wav"), "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["stoi"].get<double>(), 1.0, 1e-9);
  EXPECT_TRUE(j["si_sdr_db"].is_null());
  EXPECT_EQ(j["non_finite"]["si_sdr_db"], "inf");
}

TEST_F(MetricsCli, DifferentLengthsAreTrimmedWithANotice) {
  std::vector<float> longer = noisy;
  longer.insert(longer.end(), 4000, 0.01f);
  masa::audio_io::write_wav_mono(dir / "long.wav", 16000, longer);
  const auto r = run_masa({"metrics", "--ref", p("ref.wav"), "--deg", p("long.wav"), "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("notice: lengths differ (reference 32000 samples, degraded 36000 samples at 16000 Hz); both trimmed to the first 32000"),
            std::string::npos)
      << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["samples"].get<int>(), 32000);
  EXPECT_NEAR(j["stoi"].get<double>(), masa::metrics::stoi(clean, noisy, 16000), 1e-12);
}

TEST_F(MetricsCli, DifferentRatesAreResampledWithANotice) {
  masa::audio_io::write_wav_mono(dir / "deg48.wav", 48000, masa::dsp::resample(noisy, 16000, 48000));
  const auto r = run_masa({"metrics", "--ref", p("ref.wav"), "--deg", p("deg48.wav"), "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("deg48.wav: sample rate 48000 Hz differs from the reference's 16000 Hz; resampled to 16000 Hz"), std::string::npos)
      << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // Up and down again through libsoxr is nearly transparent for these metrics.
  EXPECT_NEAR(j["stoi"].get<double>(), masa::metrics::stoi(clean, noisy, 16000), 0.01);
  EXPECT_NEAR(j["si_sdr_db"].get<double>(), 10.0, 0.5);
}

TEST_F(MetricsCli, MultichannelIsAClearError) {
  masa::audio_io::AudioData st;
  st.sample_rate = 16000;
  st.channels = 2;
  for (float v : clean) st.samples.push_back(v), st.samples.push_back(v);
  masa::audio_io::write_wav(dir / "stereo.wav", st);
  const auto r = run_masa({"metrics", "--ref", p("stereo.wav"), "--deg", p("deg.wav")});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE((r.out + r.err).find(p("stereo.wav") + ": has 2 channels; masa metrics compares mono files (extract the reference channel first)"),
            std::string::npos)
      << r.out << r.err;
  const auto d = run_masa({"metrics", "--ref", p("ref.wav"), "--deg", p("stereo.wav")});
  EXPECT_EQ(d.rc, 1);
  EXPECT_NE((d.out + d.err).find(p("stereo.wav") + ": has 2 channels"), std::string::npos);
}

TEST_F(MetricsCli, MissingAndUnreadableFilesAreNamed) {
  const auto r = run_masa({"metrics", "--ref", p("nope.wav"), "--deg", p("deg.wav")});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE((r.out + r.err).find(p("nope.wav")), std::string::npos) << r.out << r.err;
  { std::ofstream(dir / "text.wav") << "this is not audio"; }
  const auto t = run_masa({"metrics", "--ref", p("ref.wav"), "--deg", p("text.wav")});
  EXPECT_EQ(t.rc, 1);
  EXPECT_NE((t.out + t.err).find(p("text.wav")), std::string::npos) << t.out << t.err;
}

TEST_F(MetricsCli, NonFiniteAndSilentInputsAreNamed) {
  auto bad = noisy;
  bad[123] = std::nanf("");
  masa::audio_io::write_wav_mono(dir / "nan.wav", 16000, bad);
  const auto r = run_masa({"metrics", "--ref", p("ref.wav"), "--deg", p("nan.wav")});
  EXPECT_EQ(r.rc, 1);
  // Found while the file is read in blocks, with the sample's index and time.
  EXPECT_NE((r.out + r.err).find(p("nan.wav") + ": sample 123 (t = 0.00768"), std::string::npos) << r.out << r.err;
  EXPECT_NE((r.out + r.err).find("of channel 0 is NaN; the degraded signal must be finite"), std::string::npos) << r.out << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  masa::audio_io::write_wav_mono(dir / "zero.wav", 16000, std::vector<float>(32000, 0.0f));
  const auto z = run_masa({"metrics", "--ref", p("zero.wav"), "--deg", p("deg.wav")});
  EXPECT_EQ(z.rc, 1);
  EXPECT_NE((z.out + z.err).find(p("zero.wav") + ": the reference signal is silent (every sample is zero)"), std::string::npos)
      << z.out << z.err;
}

TEST_F(MetricsCli, MissingOptionIsAUsageError) {
  EXPECT_EQ(run_masa({"metrics", "--ref", p("ref.wav")}).rc, 2);
}

TEST_F(MetricsCli, PesqIsComputedInHouseWithBothModes) {
  ::unsetenv("MASA_PESQ");
  const auto r = run_masa({"metrics", "--ref", p("ref.wav"), "--deg", p("deg.wav"), "--json"});
  ::setenv("MASA_PESQ", "off", 1);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["pesq"]["available"].get<bool>()) << j.dump();
  EXPECT_EQ(j["pesq"]["mode"], "wb");
  EXPECT_EQ(j["pesq"]["backend"], "masa (libs/metrics)");
  const double wb = j["pesq"]["mos_lqo"], nb = j["pesq"]["nb_mos_lqo"], raw = j["pesq"]["nb_raw"];
  EXPECT_NEAR(wb, masa::metrics::pesq(clean, noisy, 16000, masa::metrics::PesqMode::wideband).mos_lqo, 1e-9);
  EXPECT_NEAR(raw, masa::metrics::pesq(clean, noisy, 16000, masa::metrics::PesqMode::narrowband).raw, 1e-9);
  EXPECT_GT(wb, 1.0);
  EXPECT_LT(wb, 4.7);
  EXPECT_GT(nb, 1.0);
  EXPECT_LT(nb, 4.6);
  EXPECT_GT(raw, -0.6);
  EXPECT_LT(raw, 4.6);
  EXPECT_FALSE(j.contains("pesq_cross_check"));  // off unless asked for
}

TEST_F(MetricsCli, PesqCrossCheckComesFromAnExternalCommandWhenAskedFor) {
  // A stand-in `pesq` program on PATH that prints what the ITU reference program prints: the
  // number shown must be the backend's, parsed from its output.
  const fs::path bin = dir / "bin";
  fs::create_directories(bin);
  {
    std::ofstream s(bin / "pesq");
    s << "#!/bin/sh\n"
         "test -f ref.wav && test -f deg.wav || exit 3\n"
         "echo \"args: $*\"\n"
         "echo 'P.862.2 Prediction (MOS-LQO):  = 3.217'\n";
  }
  fs::permissions(bin / "pesq", fs::perms::owner_all);
  const std::string old_path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", (bin.string() + ":" + old_path).c_str(), 1);
  ::setenv("MASA_PESQ_CROSS_CHECK", "command", 1);
  const auto r = run_masa({"metrics", "--ref", p("ref.wav"), "--deg", p("deg.wav"), "--json"});
  ::setenv("PATH", old_path.c_str(), 1);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["pesq_cross_check"]["available"].get<bool>()) << j.dump();
  EXPECT_DOUBLE_EQ(j["pesq_cross_check"]["mos_lqo"].get<double>(), 3.217);
  EXPECT_EQ(j["pesq_cross_check"]["mode"], "wb");
  // Without any backend it says so instead of inventing a number.
  ::setenv("PATH", "/nonexistent", 1);
  const auto n = run_masa({"metrics", "--ref", p("ref.wav"), "--deg", p("deg.wav"), "--json"});
  ::setenv("PATH", old_path.c_str(), 1);
  ::unsetenv("MASA_PESQ_CROSS_CHECK");
  ASSERT_EQ(n.rc, 0) << n.err;
  const auto jn = nlohmann::json::parse(n.out);
  EXPECT_FALSE(jn["pesq_cross_check"]["available"].get<bool>());
  EXPECT_EQ(jn["pesq_cross_check"]["reason"], "no `pesq` command on PATH");
  EXPECT_FALSE(jn["pesq_cross_check"].contains("mos_lqo"));
}

TEST_F(MetricsCli, LongFilesAreScoredInSegmentsReadInBlocks) {
  // --segment 0.75 on 2 s: three equal segments, each scored as if it were its own pair, and the
  // reported values their length-weighted means.
  const auto r = run_masa({"metrics", "--ref", p("ref.wav"), "--deg", p("deg.wav"), "--json", "--segment", "0.75"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("segments")) << j.dump();
  ASSERT_EQ(j["segments"].size(), 3u);
  EXPECT_EQ(j["samples"].get<int>(), 32000);
  double stoi = 0, sdr = 0;
  size_t at = 0;
  for (size_t i = 0; i < 3; ++i) {
    const size_t len = 32000 / 3 + (i < 32000 % 3 ? 1 : 0);
    const std::vector<float> a(clean.begin() + at, clean.begin() + at + len), b(noisy.begin() + at, noisy.begin() + at + len);
    const auto& s = j["segments"][i];
    EXPECT_DOUBLE_EQ(s["t_s"][0].get<double>(), static_cast<double>(at) / 16000);
    EXPECT_NEAR(s["stoi"].get<double>(), masa::metrics::stoi(a, b, 16000), 1e-12);
    EXPECT_NEAR(s["sdr_db"].get<double>(), masa::metrics::bss_eval_sdr(a, b).sdr_db, 1e-9);
    stoi += static_cast<double>(len) * s["stoi"].get<double>();
    sdr += static_cast<double>(len) * s["sdr_db"].get<double>();
    at += len;
  }
  EXPECT_NEAR(j["stoi"].get<double>(), stoi / 32000, 1e-12);
  EXPECT_NEAR(j["sdr_db"].get<double>(), sdr / 32000, 1e-9);
  EXPECT_NE(r.err.find("notice: scored in 3 segments of 0.667 s; the values are their length-weighted means"), std::string::npos) << r.err;
  // Shorter than the default segment, or --segment 0: one piece, no segments listed.
  for (const auto& extra : {std::vector<std::string>{}, std::vector<std::string>{"--segment", "0"}}) {
    std::vector<std::string> args = {"metrics", "--ref", p("ref.wav"), "--deg", p("deg.wav"), "--json"};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto w = run_masa(args);
    ASSERT_EQ(w.rc, 0) << w.err;
    const auto jw = nlohmann::json::parse(w.out);
    EXPECT_FALSE(jw.contains("segments"));
    EXPECT_DOUBLE_EQ(jw["stoi"].get<double>(), masa::metrics::stoi(clean, noisy, 16000));
  }
  EXPECT_EQ(run_masa({"metrics", "--ref", p("ref.wav"), "--deg", p("deg.wav"), "--segment", "-1"}).rc, 2);
}
