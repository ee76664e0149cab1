#pragma once
// Our table beside the MASA paper's. The paper's numbers are its Table "globalresults"
// (§ Results, "Comparison between configurations": the 120-s car-horn recording, scored over its
// last 30 s; LaTeX label tab:globalresults), copied here with the paper's four decimals.
// DOACorrectionMix is not in the paper.
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "masa/evaluation/scene_eval.hpp"

namespace masa::evaluation {

struct PaperRow {
  std::string_view set;
  double doa_error_deg, stoi, pesq, sdr_db;
};
std::span<const PaperRow> paper_global_results();
const PaperRow* paper_row(std::string_view set);

// The shape the demo must reproduce: DOACorrection better than FrequencySelection better than
// Linear on average DOA error, STOI and SDR, and DOACorrection's average error at most 3°.
struct OrderingCheck {
  bool evaluated = false;  // all of Linear, FrequencySelection, DOACorrection were scored
  bool holds = false;
  std::vector<std::string> lines;  // one per criterion: "holds" / "fails" with the numbers
};
OrderingCheck check_paper_ordering(const std::vector<SetScore>& rows);

// | set | avg DOA error (°) | paper | STOI | paper | PESQ | paper | SDR (dB) | paper | ESTOI | SI-SDR (dB) |
std::string comparison_markdown(const std::vector<SetScore>& rows);

}  // namespace masa::evaluation
