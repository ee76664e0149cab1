// The torch checkpoint reader and the converter on checkpoints written by CPython's pickler in
// torch's two formats (data/make_checkpoints.py) and by libtorch (data/tiny_demucs_libtorch.th,
// written by training/nn_parity's masa-demucs-torch-checkpoint).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "masa/enhancement/demucs_convert.hpp"
#include "masa/nn/safetensors.hpp"
#include "masa/nn/torch_checkpoint.hpp"

using namespace masa;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {
fs::path data(const std::string& name) { return fs::path(MASA_SOURCE_DIR) / "tests/enhancement/data" / name; }
fs::path tmp(const std::string& name) {
  auto d = fs::temp_directory_path() / ("masa_conv_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

void expect_same_tensors(const enhancement::ConvertedModel& m, const nn::SafeTensors& ref) {
  ASSERT_EQ(m.tensors.size(), ref.tensors().size());
  for (const auto& [name, t] : ref.tensors()) {
    ASSERT_TRUE(m.tensors.count(name)) << name;
    EXPECT_EQ(m.tensors.at(name).shape, t.shape) << name;
    EXPECT_EQ(m.tensors.at(name).data, t.data) << name;
  }
}

std::string convert_error(const fs::path& p) {
  try {
    enhancement::convert_denoiser_checkpoint(nn::read_torch_checkpoint(p), {});
  } catch (const nn::WeightError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(TorchCheckpoint, LegacyBareStateDict) {
  const auto ck = nn::read_torch_checkpoint(data("tiny_dns_legacy.th"));
  EXPECT_EQ(ck.format, "legacy");
  EXPECT_EQ(ck.layout, "state_dict");
  EXPECT_TRUE(ck.kwargs.empty());
  const auto m = enhancement::convert_denoiser_checkpoint(ck, {});
  EXPECT_EQ(m.architecture, "demucs");
  EXPECT_EQ(m.config.hidden, 4);
  EXPECT_EQ(m.config.depth, 2);
  EXPECT_EQ(m.config.resample, 4);  // hub default: not in the weights
  EXPECT_EQ(m.config.lstm_layers, 2);
  EXPECT_TRUE(m.config.causal);
  expect_same_tensors(m, nn::SafeTensors::load(data("tiny_dns_legacy.ref.safetensors")));
}

TEST(TorchCheckpoint, ZipPackageWithKwargs) {
  const auto ck = nn::read_torch_checkpoint(data("tiny_demucs_package_zip.th"));
  EXPECT_EQ(ck.format, "zip");
  EXPECT_EQ(ck.layout, "package");
  EXPECT_EQ(ck.class_name, "denoiser.demucs.Demucs");
  EXPECT_EQ(ck.kwargs.at("resample"), "2");
  EXPECT_EQ(ck.kwargs.at("causal"), "true");
  const auto m = enhancement::convert_denoiser_checkpoint(ck, {});
  EXPECT_EQ(m.config.resample, 2);
  EXPECT_DOUBLE_EQ(m.config.floor, 0.001);
  expect_same_tensors(m, nn::SafeTensors::load(data("tiny_demucs_package_zip.ref.safetensors")));
}

TEST(TorchCheckpoint, LegacyDemucsMixTrainingCheckpoint) {
  const auto ck = nn::read_torch_checkpoint(data("tiny_demucsmix_checkpoint_legacy.th"));
  EXPECT_EQ(ck.layout, "checkpoint");
  const auto m = enhancement::convert_denoiser_checkpoint(ck, {});
  EXPECT_EQ(m.architecture, "demucsmix");
  EXPECT_EQ(m.config.lstm_layers, 1);
  EXPECT_EQ(m.config.resample, 1);
  expect_same_tensors(m, nn::SafeTensors::load(data("tiny_demucsmix_checkpoint_legacy.ref.safetensors")));
}

TEST(TorchCheckpoint, LibtorchWrittenZipStateDict) {
  const auto ck = nn::read_torch_checkpoint(data("tiny_demucs_libtorch.th"));
  EXPECT_EQ(ck.format, "zip");
  EXPECT_EQ(ck.layout, "state_dict");
  const auto m = enhancement::convert_denoiser_checkpoint(ck, {});
  const auto ref = nn::SafeTensors::load(data("tiny_demucs_libtorch.ref.safetensors"));
  expect_same_tensors(m, ref);
  EXPECT_EQ(m.config.hidden, std::stoi(ref.meta("hidden")));
}

TEST(TorchCheckpoint, ConvertedFileLoadsWithMetadata) {
  enhancement::ConvertOptions opt;
  opt.source = "tiny_dns_legacy.th";
  const auto m = enhancement::convert_denoiser_checkpoint(nn::read_torch_checkpoint(data("tiny_dns_legacy.th")), opt);
  nn::write_safetensors(tmp("dns.safetensors"), m.tensors, m.metadata);
  const auto st = nn::SafeTensors::load(tmp("dns.safetensors"));
  EXPECT_EQ(st.meta("architecture"), "demucs");
  EXPECT_EQ(st.meta("sample_rate"), "16000");
  EXPECT_EQ(st.meta("source"), "tiny_dns_legacy.th");
  EXPECT_EQ(st.meta("source_format"), "legacy state_dict");
  EXPECT_NO_THROW(enhancement::DemucsWeights::load(st));
}

TEST(TorchCheckpoint, OverridesApplyToBareStateDicts) {
  enhancement::ConvertOptions opt;
  opt.resample = 1;
  const auto m = enhancement::convert_denoiser_checkpoint(nn::read_torch_checkpoint(data("tiny_dns_legacy.th")), opt);
  EXPECT_EQ(m.config.resample, 1);
}

TEST(TorchCheckpoint, TruncatedFilesNameTheProblem) {
  for (const char* name : {"tiny_dns_legacy.th", "tiny_demucs_package_zip.th"}) {
    const auto src = data(name);
    const auto cut = tmp(std::string("cut_") + name);
    fs::copy_file(src, cut, fs::copy_options::overwrite_existing);
    fs::resize_file(cut, fs::file_size(src) - 200);
    const auto msg = convert_error(cut);
    EXPECT_FALSE(msg.empty()) << name;
    EXPECT_THAT(msg, HasSubstr(cut.string())) << name;
  }
  // Cut inside the raw data of a legacy file: the message names the tensor.
  const auto cut = tmp("cut_tensor.th");
  fs::copy_file(data("tiny_dns_legacy.th"), cut, fs::copy_options::overwrite_existing);
  fs::resize_file(cut, fs::file_size(cut) - 4);
  EXPECT_THAT(convert_error(cut), HasSubstr("tensor '"));
  EXPECT_THAT(convert_error(cut), HasSubstr("truncated"));
}

// Found by fuzz/fuzz_torch_checkpoint: a zip entry whose size field claims gigabytes made the
// reader allocate them before reading a byte.
TEST(TorchCheckpoint, AZipEntryThatClaimsTooMuchIsRefusedBeforeAllocating) {
  const auto bad = fs::path(MASA_SOURCE_DIR) / "fuzz" / "regressions" / "torch_checkpoint" / "huge_entry_size.th";
  EXPECT_THAT(convert_error(bad), HasSubstr("the archive is corrupt"));
  EXPECT_THAT(convert_error(bad), HasSubstr(bad.string()));
}

// Found by fuzz/fuzz_torch_checkpoint (LeakSanitizer): a list appended to itself through the memo
// was a cycle of shared pointers, never freed. It is refused, and too deep a nesting too.
TEST(TorchCheckpoint, ASelfReferencingOrTooDeepPickleIsRefused) {
  const auto cyclic = tmp("cyclic.th");
  {
    std::ofstream f(cyclic, std::ios::binary);
    f << std::string("\x80\x02]q\x00" "h\x00" "a.", 9);  // PROTO 2, [], memo 0, get 0, APPEND, STOP
  }
  EXPECT_THAT(convert_error(cyclic), HasSubstr("a structure that contains itself"));
  const auto deep = tmp("deep.th");
  {
    std::ofstream f(deep, std::ios::binary);
    f << "\x80\x02" << std::string(20000, ']') << std::string(19999, 'a') << '.';
  }
  EXPECT_THAT(convert_error(deep), HasSubstr("nests more than 10000 levels deep"));
}

TEST(TorchCheckpoint, NotACheckpointAndMissingTensor) {
  std::ofstream(tmp("junk.th")) << "hello world";
  EXPECT_THAT(convert_error(tmp("junk.th")), HasSubstr("neither a zip-format nor a legacy torch checkpoint"));
  EXPECT_THAT(convert_error(tmp("absent.th")), HasSubstr("cannot open"));
  // A state_dict that lacks one official tensor.
  auto ck = nn::read_torch_checkpoint(data("tiny_dns_legacy.th"));
  ck.state.erase("lstm.lstm.bias_hh_l1");
  try {
    enhancement::convert_denoiser_checkpoint(ck, {});
    FAIL();
  } catch (const nn::WeightError& e) {
    EXPECT_THAT(e.what(), HasSubstr("tensor 'lstm.lstm.bias_hh_l1' is missing"));
  }
  ck = nn::read_torch_checkpoint(data("tiny_dns_legacy.th"));
  ck.state["decoder.0.2.weight"].shape = {8, 3, 8};
  try {
    enhancement::convert_denoiser_checkpoint(ck, {});
    FAIL();
  } catch (const nn::WeightError& e) {
    EXPECT_THAT(e.what(), HasSubstr("tensor 'decoder.0.2.weight' has shape (8, 3, 8), expected (8, 4, 8)"));
  }
}
