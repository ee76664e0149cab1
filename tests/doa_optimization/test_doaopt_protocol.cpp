// The synthetic-landscape protocol at the paper's default parameters (t_h 1.5 s, η 0.3): a
// regression guard on the numbers in docs/results/doaoptimizer.md, not the full-pipeline
// acceptance. With θ_est only at the start the optimizer must keep most runs good up to 20°.
#include <gtest/gtest.h>

#include "doaopt_protocol.hpp"

using namespace masa::doaopt;
using namespace masa::doaopt::test;

TEST(DoaOptProtocol, DefaultParametersInitialErrorOnly) {
  for (QualityType t : {QualityType::Sdr, QualityType::Stoi}) {
    ClosedLoopConfig c;
    c.type = t;
    c.landscape = t == QualityType::Sdr ? sdr_landscape() : stoi_landscape();
    c.est_stream = false;
    const ProtocolRow r = run_protocol(c);
    for (size_t e = 0; e + 1 < kProtocolErrors.size(); ++e) {
      EXPECT_GE(r.good[e], 6) << (t == QualityType::Sdr ? "SDR" : "STOI") << " error " << kProtocolErrors[e];
    }
  }
}

TEST(DoaOptProtocol, ReportHasEveryTable) {
  const std::string md = protocol_report(/*quick=*/true);
  EXPECT_NE(md.find("| SDR |"), std::string::npos);
  EXPECT_NE(md.find("| STOI |"), std::string::npos);
}
