#pragma once
// safetensors files: 8-byte little-endian header length, a JSON header
// {"name": {"dtype": "F32", "shape": [...], "data_offsets": [begin, end]}, "__metadata__": {str: str}},
// then the raw little-endian tensor bytes. Only F32 is read and written (every model here is fp32).
#include <cstdint>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace masa::nn {

// Any problem with a weight file; the message names the file and, where there is one, the tensor.
struct WeightError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A dense fp32 tensor, row-major (PyTorch's contiguous layout).
struct Tensor {
  std::vector<int64_t> shape;
  std::vector<float> data;
  int64_t numel() const;
};

std::string shape_to_string(const std::vector<int64_t>& shape);

class SafeTensors {
 public:
  // Reads the whole file; throws WeightError on a malformed header, an unsupported dtype, a
  // size that does not match the shape, or data that runs past the end of the file.
  static SafeTensors load(const std::filesystem::path& path);

  bool contains(const std::string& name) const { return tensors_.count(name) != 0; }
  // The tensor `name`, checked against `expected_shape`; throws WeightError naming the tensor.
  const Tensor& get(const std::string& name, const std::vector<int64_t>& expected_shape) const;
  // The tensor `name` whatever its shape (throws when missing).
  const Tensor& get(const std::string& name) const;
  const std::map<std::string, Tensor>& tensors() const { return tensors_; }
  const std::map<std::string, std::string>& metadata() const { return metadata_; }
  // Metadata value or throws WeightError naming the key.
  const std::string& meta(const std::string& key) const;
  // The metadata value parsed whole as an int / a finite number; WeightError ("PATH: metadata
  // 'KEY' = 'VALUE' is not an integer") otherwise, so no absurd value reaches a cast.
  int meta_int(const std::string& key) const;
  double meta_real(const std::string& key) const;
  const std::filesystem::path& path() const { return path_; }

  std::map<std::string, Tensor>& mutable_tensors() { return tensors_; }
  std::map<std::string, std::string>& mutable_metadata() { return metadata_; }

 private:
  std::filesystem::path path_;
  std::map<std::string, Tensor> tensors_;
  std::map<std::string, std::string> metadata_;
};

// Writes tensors (in name order) and metadata; atomic (temp file, then rename).
void write_safetensors(const std::filesystem::path& path, const std::map<std::string, Tensor>& tensors,
                       const std::map<std::string, std::string>& metadata);

}  // namespace masa::nn
