// The paper's Table globalresults and the ordering check the demo prints.
#include <gtest/gtest.h>

#include "masa/evaluation/paper_comparison.hpp"

namespace {

masa::evaluation::SetScore row(const std::string& set, double doa, double stoi, double sdr) {
  masa::evaluation::SetScore r;
  r.set = set;
  r.doa = masa::metrics::DoaErrorResult{};
  r.doa->mean_abs_deg = doa;
  r.speech.stoi = stoi;
  r.speech.sdr_db = sdr;
  return r;
}

TEST(PaperComparison, TableGlobalResultsAsPrinted) {
  ASSERT_EQ(masa::evaluation::paper_global_results().size(), 3u);
  const auto* d = masa::evaluation::paper_row("DOACorrection");
  ASSERT_NE(d, nullptr);
  EXPECT_DOUBLE_EQ(d->doa_error_deg, 2.0378);
  EXPECT_DOUBLE_EQ(d->stoi, 0.8774);
  EXPECT_DOUBLE_EQ(d->pesq, 1.5122);
  EXPECT_DOUBLE_EQ(d->sdr_db, 16.7946);
  EXPECT_DOUBLE_EQ(masa::evaluation::paper_row("Linear")->sdr_db, -0.1961);
  EXPECT_EQ(masa::evaluation::paper_row("DOACorrectionMix"), nullptr);
}

TEST(PaperComparison, OrderingHoldsOnThePapersOwnNumbers) {
  std::vector<masa::evaluation::SetScore> rows;
  for (const auto& p : masa::evaluation::paper_global_results()) rows.push_back(row(std::string(p.set), p.doa_error_deg, p.stoi, p.sdr_db));
  const auto c = masa::evaluation::check_paper_ordering(rows);
  EXPECT_TRUE(c.evaluated);
  EXPECT_TRUE(c.holds);
  ASSERT_EQ(c.lines.size(), 4u);
  EXPECT_EQ(c.lines[0], "holds: avg DOA error DOACorrection < FrequencySelection < Linear (DOACorrection 2.04, FrequencySelection 5.40, Linear 90.16)");
}

TEST(PaperComparison, EachCriterionCanFail) {
  // Ordered, but DOACorrection 3.5° > 3°.
  auto c = masa::evaluation::check_paper_ordering({row("Linear", 20, 0.7, 1), row("FrequencySelection", 5, 0.8, 5), row("DOACorrection", 3.5, 0.9, 9)});
  EXPECT_FALSE(c.holds);
  EXPECT_EQ(c.lines.back(), "FAILS: DOACorrection avg DOA error <= 3° (3.50°)");
  // STOI out of order.
  c = masa::evaluation::check_paper_ordering({row("Linear", 20, 0.85, 1), row("FrequencySelection", 5, 0.8, 5), row("DOACorrection", 2, 0.9, 9)});
  EXPECT_FALSE(c.holds);
  EXPECT_EQ(c.lines[1].rfind("FAILS: STOI", 0), 0u) << c.lines[1];
  // A set without /theta fails the DOA criterion instead of passing it by NaN.
  auto no_doa = row("DOACorrection", 2, 0.9, 9);
  no_doa.doa.reset();
  c = masa::evaluation::check_paper_ordering({row("Linear", 20, 0.7, 1), row("FrequencySelection", 5, 0.8, 5), no_doa});
  EXPECT_FALSE(c.holds);
  EXPECT_EQ(c.lines[0].rfind("FAILS", 0), 0u);
  // Without the three sets there is nothing to check.
  EXPECT_FALSE(masa::evaluation::check_paper_ordering({row("Linear", 20, 0.7, 1)}).evaluated);
}

TEST(PaperComparison, MarkdownPutsThePaperBesideOurs) {
  auto mix = row("DOACorrectionMix", 1.5, 0.91, 11);
  const std::string md = masa::evaluation::comparison_markdown({row("Linear", 12.345, 0.5, -1), mix});
  EXPECT_NE(md.find("| Linear | 12.35 | 90.16 | 0.500 | 0.717 | n/a | 1.16 | -1.00 | -0.20 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| DOACorrectionMix | 1.50 | — | 0.910 | — | n/a | — | 11.00 | — |"), std::string::npos) << md;
}

}  // namespace
