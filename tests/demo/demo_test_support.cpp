#include "demo_test_support.hpp"

#include <fstream>
#include <sstream>

#include "masa/enhancement/demucs.hpp"
#include "masa/enhancement/lstm_mask.hpp"
#include "masa/nn/safetensors.hpp"
#include "masa/quality_estimation/qe_small.hpp"

namespace masa::test {

DemoModels write_random_demo_models(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  DemoModels m{dir / "demucs.safetensors", dir / "demucsmix.safetensors", dir / "qe.safetensors",
               dir / "lstmmask.safetensors", dir / "lstmmaskmix.safetensors"};
  enhancement::DemucsConfig c;
  c.hidden = 8;
  c.depth = 4;
  c.resample = 1;
  auto meta = c.to_metadata();
  meta["architecture"] = enhancement::kArchDemucs;
  nn::write_safetensors(m.demucs, enhancement::demucs_random_state(c, enhancement::kArchDemucs, 1), meta);
  meta["architecture"] = enhancement::kArchDemucsMix;
  nn::write_safetensors(m.demucsmix, enhancement::demucs_random_state(c, enhancement::kArchDemucsMix, 2), meta);
  nn::write_safetensors(m.qe, quality::qe_small_random_state(3), quality::qe_small_metadata());
  enhancement::LstmMaskConfig mc;
  mc.hidden = 16;
  nn::write_safetensors(m.lstmmask, enhancement::lstm_mask_random_state(mc, 4), mc.to_metadata());
  mc.inputs = 2;
  nn::write_safetensors(m.lstmmaskmix, enhancement::lstm_mask_random_state(mc, 5), mc.to_metadata());
  return m;
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> model_overrides(const DemoModels& m) {
  return {"--set", "lstmmask.model=" + m.lstmmask.string(), "--set", "lstmmaskmix.model=" + m.lstmmaskmix.string(),
          "--set", "onlinesqa.model=" + m.qe.string()};
}

}  // namespace masa::test
