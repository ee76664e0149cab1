// PyTorch checkpoints (zip and legacy pickle), as `masa convert-demucs` reads them. Only
// WeightError is expected.
#include "fuzz_input.hpp"
#include "masa/nn/torch_checkpoint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = masa::fuzz::input_file(data, size, ".th");
  try {
    (void)masa::nn::read_torch_checkpoint(path);
  } catch (const masa::nn::WeightError&) {
  }
  return 0;
}
