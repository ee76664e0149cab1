#include "libsvm_model_check.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "masa/classification/urban_classifier.hpp"

namespace masa::classification::detail {

namespace {

struct Reader {
  std::ifstream in;
  std::string path;
  long line_no = 0;
  [[noreturn]] void fail(const std::string& what) const {
    throw ModelError(path + ": line " + std::to_string(line_no) + ": " + what + " (not a complete libsvm model)");
  }
  bool next(std::string& line) {
    if (!std::getline(in, line)) return false;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  }
};

// Strict number parsing: the whole token, finite.
bool parse_double(const std::string& t, double& v) {
  if (t.empty()) return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtod(t.c_str(), &end);
  return errno == 0 && end == t.c_str() + t.size() && std::isfinite(v);
}
bool parse_long(const std::string& t, long& v) {
  if (t.empty()) return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtol(t.c_str(), &end, 10);
  return errno == 0 && end == t.c_str() + t.size();
}

std::vector<std::string> tokens(const std::string& line) {
  std::istringstream s(line);
  std::vector<std::string> out;
  for (std::string t; s >> t;) out.push_back(t);
  return out;
}

}  // namespace

void check_libsvm_model_file(const std::filesystem::path& file) {
  Reader r;
  r.path = file.string();
  r.in.open(file);
  if (!r.in) throw ModelError(r.path + ": cannot be read");
  long nr_class = -1, total_sv = -1;
  std::vector<long> nr_sv;
  bool have_rho = false, have_label = false, have_gamma = false;
  std::set<std::string> seen;
  std::string line;
  for (;;) {
    if (!r.next(line)) r.fail("the file ends before the SV section");
    const auto t = tokens(line);
    if (t.empty()) r.fail("empty header line");
    const std::string& key = t[0];
    if (key == "SV") break;
    // libsvm allocates a header array each time its key appears, leaking the one before.
    if (!seen.insert(key).second) r.fail("'" + key + "' given twice");
    auto count_of = [&](size_t n) {
      if (t.size() != n + 1) r.fail("'" + key + "' needs " + std::to_string(n) + " values, has " + std::to_string(t.size() - 1));
    };
    if (key == "svm_type") {
      if (t.size() != 2 || t[1] != "c_svc") r.fail("svm_type must be c_svc");
    } else if (key == "kernel_type") {
      if (t.size() != 2 || t[1] != "rbf") r.fail("kernel_type must be rbf");
    } else if (key == "gamma") {
      double g = 0;
      if (t.size() != 2 || !parse_double(t[1], g) || !(g > 0)) r.fail("gamma must be one positive number");
      have_gamma = true;
    } else if (key == "nr_class") {
      if (t.size() != 2 || !parse_long(t[1], nr_class) || nr_class < 2 || nr_class > 1000) r.fail("nr_class must be in [2, 1000]");
    } else if (key == "total_sv") {
      if (t.size() != 2 || !parse_long(t[1], total_sv) || total_sv < 1 || total_sv > 10000000)
        r.fail("total_sv must be in [1, 1e7]");
    } else if (key == "rho" || key == "probA" || key == "probB") {
      if (nr_class < 0) r.fail("'" + key + "' before nr_class");
      count_of(static_cast<size_t>(nr_class * (nr_class - 1) / 2));
      for (size_t i = 1; i < t.size(); ++i) {
        double v = 0;
        if (!parse_double(t[i], v)) r.fail("'" + key + "' value " + std::to_string(i) + " is not a finite number");
      }
      if (key == "rho") have_rho = true;
    } else if (key == "label" || key == "nr_sv") {
      if (nr_class < 0) r.fail("'" + key + "' before nr_class");
      count_of(static_cast<size_t>(nr_class));
      for (size_t i = 1; i < t.size(); ++i) {
        long v = 0;
        if (!parse_long(t[i], v) || v < 0) r.fail("'" + key + "' value " + std::to_string(i) + " is not a count or label >= 0");
        if (key == "nr_sv") nr_sv.push_back(v);
      }
      if (key == "label") have_label = true;
    } else {
      r.fail("unknown header field '" + key + "'");
    }
  }
  if (nr_class < 0 || total_sv < 0 || !have_rho || !have_label || nr_sv.empty() || !have_gamma)
    r.fail("the header lacks one of gamma, nr_class, total_sv, rho, label, nr_sv");
  long sum = 0;
  for (long v : nr_sv) sum += v;
  if (sum != total_sv) r.fail("nr_sv adds up to " + std::to_string(sum) + ", total_sv says " + std::to_string(total_sv));
  // Support vectors: nr_class − 1 coefficients, then index:value with increasing indices.
  for (long k = 0; k < total_sv; ++k) {
    if (!r.next(line)) r.fail("support vector " + std::to_string(k + 1) + " of " + std::to_string(total_sv) + " is missing");
    const auto t = tokens(line);
    if (t.size() < static_cast<size_t>(nr_class - 1)) r.fail("a support vector needs " + std::to_string(nr_class - 1) + " coefficients");
    for (long c = 0; c < nr_class - 1; ++c) {
      double v = 0;
      if (!parse_double(t[static_cast<size_t>(c)], v)) r.fail("coefficient " + std::to_string(c + 1) + " is not a finite number");
    }
    long last = 0;
    for (size_t i = static_cast<size_t>(nr_class - 1); i < t.size(); ++i) {
      const auto colon = t[i].find(':');
      long idx = 0;
      double v = 0;
      if (colon == std::string::npos || !parse_long(t[i].substr(0, colon), idx) || !parse_double(t[i].substr(colon + 1), v))
        r.fail("'" + t[i] + "' is not index:value");
      if (idx <= last) r.fail("feature indices must increase from 1");
      last = idx;
    }
  }
  while (r.next(line)) {
    if (!tokens(line).empty()) r.fail("text after the last of the " + std::to_string(total_sv) + " support vectors");
  }
}

}  // namespace masa::classification::detail
