// safetensors weight files, as the agents load them: the header, then the model configs read
// from its metadata (absurd numbers must be refused, never cast). Only WeightError and
// std::invalid_argument (a config that validate() refuses) are expected.
#include <stdexcept>

#include "fuzz_input.hpp"
#include "masa/enhancement/demucs.hpp"
#include "masa/enhancement/lstm_mask.hpp"
#include "masa/nn/safetensors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = masa::fuzz::input_file(data, size, ".safetensors");
  try {
    const auto st = masa::nn::SafeTensors::load(path);
    size_t values = 0;
    for (const auto& [name, t] : st.tensors()) values += static_cast<size_t>(t.numel());
    (void)values;
    const auto arch = st.metadata().find("architecture");
    if (arch == st.metadata().end()) return 0;
    if (arch->second == masa::enhancement::kArchDemucs) (void)masa::enhancement::DemucsWeights::load(st);
    if (arch->second == masa::enhancement::kArchDemucsMix) (void)masa::enhancement::DemucsMixWeights::load(st);
    if (arch->second.rfind("lstmmask", 0) == 0) (void)masa::enhancement::LstmMaskWeights::load(st);
  } catch (const masa::nn::WeightError&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
