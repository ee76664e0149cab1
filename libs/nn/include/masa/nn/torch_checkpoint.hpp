#pragma once
// Reads PyTorch checkpoint files without Python: the zip format (torch >= 1.6: a zip archive with
// <root>/data.pkl and <root>/data/<key>) and the legacy format (torch < 1.6: consecutive pickles —
// magic, protocol, sys info, the object, storage keys — followed by the raw storages).
// Understands the three layouts the denoiser writes: a bare state_dict (hub files), a package
// {class, args, kwargs, state} (best.th) and a training checkpoint {model: package, best_state, …}.
#include <filesystem>
#include <map>
#include <string>

#include "masa/nn/safetensors.hpp"

namespace masa::nn {

struct TorchCheckpoint {
  std::string format;      // "zip" or "legacy"
  std::string layout;      // "state_dict", "package" or "checkpoint"
  std::string class_name;  // the package's class global, e.g. "denoiser.demucs.Demucs" (empty for state_dicts)
  std::map<std::string, Tensor> state;         // the model's tensors as fp32, row-major, official key names
  std::map<std::string, std::string> kwargs;   // package constructor kwargs (numbers, bools as "true"/"false", strings)
};

// Throws WeightError naming the file (and the tensor, for storage problems).
TorchCheckpoint read_torch_checkpoint(const std::filesystem::path& path);

}  // namespace masa::nn
