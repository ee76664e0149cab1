// libsvm model files: whatever the pre-check accepts, libsvm itself must then read without
// crashing (the check exists because libsvm trusts the header's counts). Only ModelError is
// expected from the check.
#include <libsvm/svm.h>

#include "../libs/classification/src/libsvm_model_check.hpp"
#include "fuzz_input.hpp"
#include "masa/classification/urban_classifier.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = masa::fuzz::input_file(data, size, ".model");
  try {
    masa::classification::detail::check_libsvm_model_file(path);
  } catch (const masa::classification::ModelError&) {
    return 0;
  }
  svm_model* m = svm_load_model(path.c_str());
  if (m != nullptr) svm_free_and_destroy_model(&m);
  return 0;
}
