// The manifest table (CSV round trip, rater columns) and the report's agreement statistics,
// checked against hand computation.
#include <gtest/gtest.h>

#include <cmath>

#include "manifest.h"
#include "report.h"
#include "terrafis/tuner/labeled_set.h"

namespace terrafis::label {
namespace {

TEST(LabelTable, RoundTripKeepsEveryColumnAndQuotesWhatNeedsIt) {
  Table table;
  std::string error;
  ASSERT_TRUE(ParseTable(
      "\xEF\xBB\xBFid, note ,label_raw\r\na,\"x, y\",3\n\nb,\"say \"\"hi\"\"\",\n", &table, &error))
      << error;
  EXPECT_EQ(table.columns, (std::vector<std::string>{"id", "note", "label_raw"}));
  ASSERT_EQ(table.rows.size(), 2u);
  EXPECT_EQ(table.rows[0][1], "x, y");
  EXPECT_EQ(table.rows[1][1], "say \"hi\"");
  EXPECT_EQ(FormatTable(table), "id,note,label_raw\na,\"x, y\",3\nb,\"say \"\"hi\"\"\",\n");
  Table again;
  ASSERT_TRUE(ParseTable(FormatTable(table), &again, &error));
  EXPECT_EQ(again.rows, table.rows);
}

TEST(LabelTable, ReportsBrokenRows) {
  Table table;
  std::string error;
  EXPECT_FALSE(ParseTable("id,a\nx,1,2\n", &table, &error));
  EXPECT_EQ(error, "line 2: expected 2 fields, found 3");
  EXPECT_FALSE(ParseTable("id,a\n\"x,1\n", &table, &error));
  EXPECT_EQ(error, "line 2: unterminated quoted field");
  EXPECT_FALSE(ParseTable("\n\n", &table, &error));
  EXPECT_EQ(error, "empty manifest: expected a header line naming the columns");
}

TEST(LabelTable, FirstNamedRaterOwnsThePhaseColumn) {
  Table table;
  std::string error;
  ASSERT_TRUE(ParseTable("id,label_raw,label_raw_by\na,5,\nb,6,carol\n", &table, &error));
  EXPECT_TRUE(ColumnsFor(table, Phase::kRaw, "carol").primary);
  const RaterColumns dave = ColumnsFor(table, Phase::kRaw, "dave");
  EXPECT_FALSE(dave.primary);
  EXPECT_EQ(dave.rating, "label_raw.dave");
  EXPECT_EQ(dave.at, "label_raw.dave.at");
  EXPECT_EQ(dave.by, "");
  // Nobody has rated the processed phase: dave takes it.
  const RaterColumns processed = ColumnsFor(table, Phase::kProcessed, "dave");
  EXPECT_TRUE(processed.primary);
  EXPECT_EQ(processed.rating, "label_processed");
  EXPECT_EQ(processed.by, "label_processed_by");
  // The unattributed 5 is nobody's rating.
  const auto raters = RatingsOf(table, Phase::kRaw);
  ASSERT_EQ(raters.size(), 1u);
  EXPECT_EQ(raters[0].rater, "carol");
  EXPECT_FALSE(raters[0].ratings[0].has_value());
  EXPECT_EQ(raters[0].ratings[1], 6.0);
}

TEST(LabelTable, TunerIgnoresAnnotationColumns) {
  const std::string text =
      "id,slope,label_raw,label_raw_by,label_raw_at,label_raw.bob,label_raw.bob.at,"
      "label_processed\n"
      "a,0.5,4,alice,2026-12-13T21:00:00Z,6,2026-12-13T21:05:00Z,\n";
  tuner::LabeledSet set;
  std::vector<fis::Diagnostic> diagnostics;
  ASSERT_TRUE(tuner::ParseLabeledSet(text, "manifest.csv", "", {"slope"}, &set, &diagnostics))
      << diagnostics[0].Format();
  EXPECT_EQ(set.feature_names, std::vector<std::string>{"slope"});
  ASSERT_EQ(set.samples.size(), 1u);
  EXPECT_EQ(set.samples[0].label_raw, 4.0);
  // Unknown columns not starting with label_ are still errors.
  EXPECT_FALSE(tuner::ParseLabeledSet("id,slope,sloop,label_raw,label_processed\na,1,1,,\n",
                                      "manifest.csv", "", {"slope"}, &set, &diagnostics));
}

TEST(LabelAgreement, MatchesHandComputation) {
  // a = 1 2 3 4 5, b = 2 2 3 5 4. Ranks of b: 1.5 1.5 3 5 4, so Spearman =
  // 8.5 / sqrt(10 * 9.5). Half-point categories a: 2 4 6 8 10, b: 4 4 6 10 8; observed squared
  // distances 4+0+0+4+4 = 12; expected Σ_ij (a_i - b_j)² / n = 340 / 5 = 68; kappa = 1 - 12/68.
  const Agreement a = Agree({1, 2, 3, 4, 5}, {2, 2, 3, 5, 4});
  EXPECT_EQ(a.samples, 5);
  EXPECT_DOUBLE_EQ(a.mean_abs_diff, 0.6);
  EXPECT_NEAR(a.spearman, 8.5 / std::sqrt(95.0), 1e-12);
  EXPECT_NEAR(a.kappa, 1.0 - 12.0 / 68.0, 1e-12);
}

TEST(LabelAgreement, UsesOnlySamplesBothRatedAndSaysWhenUndefined) {
  const Agreement a = Agree({1, std::nullopt, 3, 4}, {1, 2, std::nullopt, 4});
  EXPECT_EQ(a.samples, 2);
  EXPECT_DOUBLE_EQ(a.mean_abs_diff, 0.0);
  EXPECT_DOUBLE_EQ(a.spearman, 1.0);
  EXPECT_DOUBLE_EQ(a.kappa, 1.0);
  const Agreement none = Agree({std::nullopt}, {1});
  EXPECT_EQ(none.samples, 0);
  EXPECT_TRUE(std::isnan(none.mean_abs_diff));
  // Constant ratings have no rank correlation.
  EXPECT_TRUE(std::isnan(Agree({5, 5, 5}, {1, 2, 3}).spearman));
}

TEST(LabelReport, ComparesPhasesAndTheFuzzySystemAndFlagsSamples) {
  Table table;
  std::string error;
  ASSERT_TRUE(ParseTable(
      "id,label_raw,label_raw_by,label_processed,label_processed_by,label_processed.bob\n"
      "a,8,al,7.5,al,7\n"
      "b,2,al,6,al,5\n"
      "c,5,al,5,al,\n"
      "d,,,,,4\n",
      &table, &error));
  const LabelReport report = BuildReport(table, {{"a", 7.0}, {"b", 6.5}, {"c", 9.0}}, "sys");
  EXPECT_EQ(report.raw_rater, "al");
  EXPECT_EQ(report.processed_rater, "al");
  ASSERT_EQ(report.samples.size(), 4u);
  EXPECT_EQ(report.samples[0].flag, "");
  EXPECT_EQ(report.samples[1].flag, "observability: raw and processed ratings differ by 4.0");
  EXPECT_EQ(report.samples[2].flag,
            "logic: the fuzzy output differs from the processed rating by 4.0");
  EXPECT_EQ(report.samples[3].flag, "");
  EXPECT_EQ(report.raw_vs_processed.samples, 3);
  EXPECT_DOUBLE_EQ(report.raw_vs_processed.mean_abs_diff, (0.5 + 4 + 0) / 3);
  // PI = Σ (FC − HC)²: raw (7−8)² + (6.5−2)² + (9−5)²; processed 0.5² + 0.5² + 4².
  EXPECT_DOUBLE_EQ(report.raw_fuzzy_pi, 1 + 20.25 + 16);
  EXPECT_DOUBLE_EQ(report.processed_fuzzy_pi, 0.25 + 0.25 + 16);
  ASSERT_EQ(report.raters.size(), 1u);
  EXPECT_EQ(report.raters[0].phase, Phase::kProcessed);
  EXPECT_EQ(report.raters[0].a, "al");
  EXPECT_EQ(report.raters[0].b, "bob");
  EXPECT_EQ(report.raters[0].agreement.samples, 2);
  EXPECT_DOUBLE_EQ(report.raters[0].agreement.mean_abs_diff, 0.75);
  const std::string text = ReportText(report);
  EXPECT_NE(text.find("b              2.0       6.0    6.5  observability"), std::string::npos)
      << text;
  EXPECT_NE(text.find("processed al vs bob: n  2  mean |diff|  0.75"), std::string::npos) << text;
}

}  // namespace
}  // namespace terrafis::label
