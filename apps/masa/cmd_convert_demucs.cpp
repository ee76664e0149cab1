// masa convert-demucs IN.th OUT.safetensors: an official denoiser checkpoint (dns48, dns64,
// master64, or a best.th / checkpoint.th of the denoiser or MASA's forks), zip or legacy torch
// format, to the safetensors weight file the demucs / demucsmix agents load.
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "command_registry.hpp"
#include "masa/enhancement/demucs_convert.hpp"
#include "masa/nn/safetensors.hpp"
#include "masa/nn/torch_checkpoint.hpp"

namespace {

std::function<int()> add_convert(CLI::App& app) {
  struct Opts {
    std::string in, out;
    int stride = 0, resample = 0;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("IN", o->in, "torch checkpoint (.th): a state_dict, a {class, kwargs, state} package or a training "
                              "checkpoint; zip or legacy format")
      ->required();
  app.add_option("OUT", o->out, "safetensors file to write")->required();
  app.add_option("--stride", o->stride,
                 "conv stride when the file has no kwargs (hub state_dicts; default 4, as dns48/dns64/master64)");
  app.add_option("--resample", o->resample, "resampling factor 1, 2 or 4 when the file has no kwargs (default 4)");
  app.add_flag("--json", o->json, "print what was converted as JSON");
  return [o] {
    using masa::cli::kExitBadInput;
    try {
      const auto ck = masa::nn::read_torch_checkpoint(o->in);
      masa::enhancement::ConvertOptions opt;
      if (o->stride) opt.stride = o->stride;
      if (o->resample) opt.resample = o->resample;
      opt.source = std::filesystem::path(o->in).filename().string();
      const auto m = masa::enhancement::convert_denoiser_checkpoint(ck, opt);
      if (!std::filesystem::path(o->out).parent_path().empty()) {
        std::filesystem::create_directories(std::filesystem::path(o->out).parent_path());
      }
      masa::nn::write_safetensors(o->out, m.tensors, m.metadata);
      int64_t params = 0;
      for (const auto& [n, t] : m.tensors) params += t.numel();
      if (o->json) {
        nlohmann::json j;
        j["input"] = o->in;
        j["output"] = o->out;
        j["format"] = ck.format;
        j["layout"] = ck.layout;
        j["architecture"] = m.architecture;
        j["tensors"] = m.tensors.size();
        j["parameters"] = params;
        j["metadata"] = m.metadata;
        j["ignored"] = m.ignored;
        std::cout << j.dump(2) << "\n";
      } else {
        std::cout << o->in << " (" << ck.format << " " << ck.layout << ") -> " << o->out << ": " << m.architecture
                  << " H=" << m.config.hidden << " depth=" << m.config.depth << " resample=" << m.config.resample
                  << " stride=" << m.config.stride << (m.config.causal ? " causal" : " non-causal") << ", "
                  << m.tensors.size() << " tensors, " << params << " parameters\n";
        for (const auto& n : m.ignored) std::cout << "  ignored tensor " << n << "\n";
      }
      return masa::cli::kExitOk;
    } catch (const masa::nn::WeightError& e) {
      std::cerr << "masa convert-demucs: " << e.what() << "\n";
      return kExitBadInput;
    } catch (const std::invalid_argument& e) {
      std::cerr << "masa convert-demucs: " << o->in << ": " << e.what() << "\n";
      return kExitBadInput;
    } catch (const std::filesystem::filesystem_error& e) {
      std::cerr << "masa convert-demucs: " << e.what() << "\n";
      return kExitBadInput;
    }
  };
}

}  // namespace

MASA_REGISTER_COMMAND("convert-demucs", "convert an official denoiser checkpoint (.th) to a safetensors weight file",
                      add_convert)
