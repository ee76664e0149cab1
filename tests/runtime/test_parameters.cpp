#include <gtest/gtest.h>

#include "masa/runtime/parameters.hpp"

using masa::rt::ParamDecl;

TEST(Parameters, DefaultIsTheBoundValueAtDeclaration) {
  double eta = 0.3;
  ParamDecl p("eta", &eta, "step size");
  EXPECT_EQ(p.default_text(), "0.3");
  ASSERT_FALSE(p.set_from_text("0.5"));
  EXPECT_DOUBLE_EQ(eta, 0.5);
  EXPECT_EQ(p.default_text(), "0.3");
  EXPECT_EQ(p.value_text(), "0.5");
}

TEST(Parameters, RangeIsCheckedAndValueKeptOnError) {
  double t = 1.5;
  ParamDecl p("wait_for_qual", &t, "hop");
  p.unit("s").range(0.1, 10);
  auto err = p.set_from_text("20");
  ASSERT_TRUE(err);
  EXPECT_EQ(*err, "expected a number in [0.1, 10] (s), got '20'");
  EXPECT_DOUBLE_EQ(t, 1.5);
  EXPECT_TRUE(p.set_from_text("abc"));
  EXPECT_TRUE(p.set_from_text("nan"));
  EXPECT_TRUE(p.set_from_text(""));
  EXPECT_TRUE(p.set_from_text("1.0x"));
  EXPECT_DOUBLE_EQ(t, 1.5);
}

TEST(Parameters, IntegersRejectFractions) {
  int k = 3;
  ParamDecl p("max_sources", &k, "K");
  p.range(1, 16);
  EXPECT_TRUE(p.set_from_text("2.5"));
  EXPECT_TRUE(p.set_from_text("0"));
  EXPECT_FALSE(p.set_from_text("16"));
  EXPECT_EQ(k, 16);
}

TEST(Parameters, BoolsAndChoices) {
  bool merge = true;
  ParamDecl b("merge_doas", &merge, "merge");
  EXPECT_FALSE(b.set_from_text("false"));
  EXPECT_FALSE(merge);
  EXPECT_FALSE(b.set_from_text("True"));
  EXPECT_TRUE(merge);
  auto err = b.set_from_text("maybe");
  ASSERT_TRUE(err);
  EXPECT_EQ(*err, "expected true or false, got 'maybe'");

  std::string q = "stoi";
  ParamDecl c("quality_type", &q, "metric");
  c.choices({"stoi", "sdr"});
  EXPECT_FALSE(c.set_from_text("sdr"));
  EXPECT_EQ(q, "sdr");
  err = c.set_from_text("pesq");
  ASSERT_TRUE(err);
  EXPECT_EQ(*err, "expected one of stoi, sdr, got 'pesq'");
  EXPECT_EQ(q, "sdr");
}
