// Writes a randomly initialised Demucs (or DemucsMix) as a libtorch zip-format state_dict (what
// torch.save(model.state_dict()) writes, official key names) and the same tensors as safetensors.
//   masa-demucs-torch-checkpoint OUT.th OUT.safetensors [demucs|demucsmix] [resample] [hidden] [depth]
#include <torch/torch.h>

#include <fstream>
#include <iostream>

#include "demucs_torch.hpp"
#include "masa/nn/safetensors.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: masa-demucs-torch-checkpoint OUT.th OUT.safetensors [demucs|demucsmix] [resample] [hidden] "
                 "[depth]\n";
    return 2;
  }
  const std::string arch = argc > 3 ? argv[3] : "demucs";
  masa::enhancement::DemucsConfig c;
  c.resample = argc > 4 ? std::stoi(argv[4]) : 4;
  c.hidden = argc > 5 ? std::stoi(argv[5]) : 4;
  c.depth = argc > 6 ? std::stoi(argv[6]) : 3;
  torch::manual_seed(2036);
  masa::training::DemucsTorch model(c, arch);
  model->rescale_convs(c.rescale);
  c10::Dict<std::string, at::Tensor> dict;
  for (const auto& p : model->named_parameters()) dict.insert(p.key(), p.value().detach());
  const auto bytes = torch::pickle_save(c10::IValue(dict));
  std::ofstream(argv[1], std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  auto meta = c.to_metadata();
  meta["architecture"] = arch;
  meta["source"] = "masa-demucs-torch-checkpoint (libtorch " + std::to_string(TORCH_VERSION_MAJOR) + "." + std::to_string(TORCH_VERSION_MINOR) + ")";
  masa::nn::write_safetensors(argv[2], model->state(), meta);
  return 0;
}
