#pragma once
// A libsvm model file read and checked before libsvm's svm_load_model sees it: libsvm trusts
// the header's counts and reads past the end of a truncated file (a support-vector line short
// is enough to crash it). Only what the urban classifier uses is accepted: c_svc, rbf.
#include <filesystem>
#include <string>

namespace masa::classification::detail {

// Throws ModelError naming the file, the line and what is wrong; returns normally when libsvm
// can read the file safely.
void check_libsvm_model_file(const std::filesystem::path& file);

}  // namespace masa::classification::detail
