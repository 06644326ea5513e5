// The labelled-set manifest reader: accepted input, and every error message in full.
#include "terrafis/tuner/labeled_set.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace terrafis::tuner {
namespace {

const std::vector<std::string> kInputs = {"small_rocks", "large_rocks", "separation", "slope"};
const std::string kHeader =
    "id,small_rocks,large_rocks,separation,slope,label_raw,label_processed\n";

std::vector<std::string> Errors(const std::string& text,
                                const std::vector<std::string>& inputs = kInputs,
                                const std::string& base_dir = "") {
  LabeledSet set;
  std::vector<fis::Diagnostic> diagnostics;
  ParseLabeledSet(text, "m.csv", base_dir, inputs, &set, &diagnostics);
  std::vector<std::string> out;
  for (const fis::Diagnostic& d : diagnostics) out.push_back(d.Header());
  return out;
}

TEST(LabeledSet, ReadsFeaturesAndLabels) {
  LabeledSet set;
  std::vector<fis::Diagnostic> diagnostics;
  ASSERT_TRUE(ParseLabeledSet(kHeader + "a,0.1,0.2,0.3,0.4,5,6.5\n\nb, 1 ,0,\"1\",0,,10\n", "m.csv",
                              "", kInputs, &set, &diagnostics));
  EXPECT_TRUE(diagnostics.empty());
  ASSERT_EQ(set.samples.size(), 2u);
  EXPECT_EQ(set.feature_names, kInputs);
  EXPECT_EQ(set.samples[0].id, "a");
  EXPECT_EQ(set.samples[0].features, (std::vector<double>{0.1, 0.2, 0.3, 0.4}));
  EXPECT_EQ(set.samples[0].label_raw, 5.0);
  EXPECT_EQ(set.samples[0].label_processed, 6.5);
  EXPECT_EQ(set.samples[1].line, 4);
  EXPECT_EQ(set.samples[1].features, (std::vector<double>{1, 0, 1, 0}));
  EXPECT_TRUE(std::isnan(set.samples[1].label_raw));
  EXPECT_EQ(set.samples[1].label_processed, 10.0);
}

TEST(LabeledSet, ColumnsInAnyOrderAndWithoutASystem) {
  LabeledSet set;
  std::vector<fis::Diagnostic> diagnostics;
  ASSERT_TRUE(ParseLabeledSet("label_processed,x,id,label_raw\n3,0.5,s1,4\n", "m.csv", "", {}, &set,
                              &diagnostics));
  EXPECT_EQ(set.feature_names, std::vector<std::string>{"x"});
  EXPECT_EQ(set.samples[0].id, "s1");
  EXPECT_EQ(set.samples[0].features, std::vector<double>{0.5});
  EXPECT_EQ(set.samples[0].label_raw, 4.0);
  EXPECT_EQ(set.samples[0].label_processed, 3.0);
}

TEST(LabeledSet, ByteOrderMarkIsSkipped) {
  LabeledSet set;
  std::vector<fis::Diagnostic> diagnostics;
  ASSERT_TRUE(ParseLabeledSet("\xEF\xBB\xBF" + kHeader + "a,0.1,0.2,0.3,0.4,5,6.5\n", "m.csv", "",
                              kInputs, &set, &diagnostics));
  ASSERT_EQ(set.samples.size(), 1u);
  EXPECT_EQ(set.samples[0].id, "a");
}

// The CSV layer the labelling tool shares: fields, line numbers, and broken rows kept in order.
TEST(ManifestCsv, FieldsLinesAndBrokenRows) {
  const CsvTable csv = ParseCsv("\n id , \"a, b\"\nx,\"say \"\"hi\"\"\"\n\n\"open,1\ny\nz,2\r\n");
  EXPECT_EQ(csv.header.line, 2);
  EXPECT_EQ(csv.header.error, "");
  EXPECT_EQ(csv.header.fields, (std::vector<std::string>{"id", "a, b"}));
  ASSERT_EQ(csv.rows.size(), 4u);
  EXPECT_EQ(csv.rows[0].line, 3);
  EXPECT_EQ(csv.rows[0].fields, (std::vector<std::string>{"x", "say \"hi\""}));
  EXPECT_EQ(csv.rows[1].line, 5);
  EXPECT_EQ(csv.rows[1].error, "unterminated quoted field");
  EXPECT_EQ(csv.rows[2].line, 6);
  EXPECT_EQ(csv.rows[2].error, "expected 2 fields, found 1");
  EXPECT_EQ(csv.rows[3].line, 7);
  EXPECT_EQ(csv.rows[3].error, "");
  EXPECT_EQ(csv.rows[3].fields, (std::vector<std::string>{"z", "2"}));
}

TEST(ManifestCsv, NoHeader) {
  const CsvTable csv = ParseCsv(" \n\t\n");
  EXPECT_EQ(csv.header.line, 0);
  EXPECT_EQ(csv.header.error, "empty manifest: expected a header line naming the columns");
  EXPECT_TRUE(csv.rows.empty());
}

TEST(LabeledSet, ShippedDefaultSetIsValidForTheTraversabilitySystem) {
  LabeledSet set;
  std::vector<fis::Diagnostic> diagnostics;
  EXPECT_TRUE(
      ReadLabeledSet(TERRAFIS_SOURCE_DIR "/labeled_sets/default", kInputs, &set, &diagnostics));
  EXPECT_TRUE(diagnostics.empty());
  EXPECT_EQ(set.samples.size(), 17u);
}

TEST(LabeledSetErrors, EmptyManifest) {
  EXPECT_EQ(Errors(""), std::vector<std::string>{
                            "m.csv:1: error: empty manifest: expected a header line naming the "
                            "columns"});
  EXPECT_EQ(Errors("\n  \n"), std::vector<std::string>{
                                  "m.csv:1: error: empty manifest: expected a header line naming "
                                  "the columns"});
}

TEST(LabeledSetErrors, HeaderOnly) {
  EXPECT_EQ(Errors(kHeader),
            std::vector<std::string>{"m.csv:1: error: no samples: the manifest has a header only"});
}

TEST(LabeledSetErrors, MissingColumns) {
  EXPECT_EQ(Errors("small_rocks,large_rocks,separation,label_raw\n0,0,0,1\n"),
            (std::vector<std::string>{
                "m.csv:1: error: missing column 'id'",
                "m.csv:1: error: missing column 'label_processed'",
                "m.csv:1: error: missing column 'slope' (an input of the system)",
            }));
  EXPECT_EQ(Errors("id,small_rocks,large_rocks,separation,slope,label_processed\na,0,0,0,0,1\n"),
            std::vector<std::string>{"m.csv:1: error: missing column 'label_raw'"});
}

TEST(LabeledSetErrors, UnknownColumn) {
  EXPECT_EQ(Errors("id,small_rocks,large_rocks,separation,slop,label_raw,label_processed\n"
                   "a,0,0,0,0,1,1\n"),
            (std::vector<std::string>{
                "m.csv:1: error: unknown column 'slop' (not an input of the system; did you mean "
                "'slope'?)",
                "m.csv:1: error: missing column 'slope' (an input of the system)",
            }));
  EXPECT_EQ(Errors("id,small_rocks,large_rocks,separation,slope,weather,label_raw,label_processed\n"
                   "a,0,0,0,0,0,1,1\n"),
            std::vector<std::string>{
                "m.csv:1: error: unknown column 'weather' (not an input of the system)"});
}

TEST(LabeledSetErrors, DuplicateAndEmptyColumnNames) {
  EXPECT_EQ(Errors("id,small_rocks,large_rocks,separation,slope,slope,,label_raw,label_processed\n"
                   "a,0,0,0,0,0,0,1,1\n"),
            (std::vector<std::string>{
                "m.csv:1: error: duplicate column 'slope'",
                "m.csv:1: error: empty column name (column 7)",
            }));
}

TEST(LabeledSetErrors, FieldCount) {
  EXPECT_EQ(Errors(kHeader + "a,0,0,0,0,1\nb,0,0,0,0,1,1,1\n"),
            (std::vector<std::string>{"m.csv:2: error: expected 7 fields, found 6",
                                      "m.csv:3: error: expected 7 fields, found 8"}));
}

TEST(LabeledSetErrors, DuplicateAndEmptyId) {
  EXPECT_EQ(Errors(kHeader + "a,0,0,0,0,1,1\n,0,0,0,0,1,1\n\na,0,0,0,0,1,1\n"),
            (std::vector<std::string>{"m.csv:3: error: empty id",
                                      "m.csv:5: error: duplicate id 'a' (first on line 2)"}));
}

TEST(LabeledSetErrors, NonNumericFields) {
  EXPECT_EQ(Errors(kHeader + "a,0,abc,0,0.5x,1,1\nb,0,0,nan,0,seven,1\nc,0,0,0,0,1,inf\n"),
            (std::vector<std::string>{
                "m.csv:2: error: 'abc' in column 'large_rocks' is not a number",
                "m.csv:2: error: '0.5x' in column 'slope' is not a number",
                "m.csv:3: error: 'nan' in column 'separation' is not a number",
                "m.csv:3: error: 'seven' in column 'label_raw' is not a number",
                "m.csv:4: error: 'inf' in column 'label_processed' is not a number",
            }));
}

TEST(LabeledSetErrors, EmptyFeature) {
  EXPECT_EQ(Errors(kHeader + "a,0,,0,0,1,1\n"),
            std::vector<std::string>{"m.csv:2: error: empty field in column 'large_rocks'"});
}

TEST(LabeledSetErrors, LabelOutsideScale) {
  EXPECT_EQ(Errors(kHeader + "a,0,0,0,0,11,1\nb,0,0,0,0,1,-0.5\nc,0,0,0,0,10,0\n"),
            (std::vector<std::string>{"m.csv:2: error: label_raw '11' is outside 0..10",
                                      "m.csv:3: error: label_processed '-0.5' is outside 0..10"}));
}

TEST(LabeledSetErrors, UnterminatedQuote) {
  EXPECT_EQ(Errors(kHeader + "\"a,0,0,0,0,1,1\n"),
            std::vector<std::string>{"m.csv:2: error: unterminated quoted field"});
}

TEST(LabeledSetErrors, MissingImage) {
  const std::filesystem::path dir =
      std::filesystem::path(TERRAFIS_BINARY_DIR) / "tuner_test_images";
  std::filesystem::create_directories(dir / "img");
  std::ofstream(dir / "img" / "a_left.png") << "not really a png";
  const std::string text =
      "id,left,right,small_rocks,large_rocks,separation,slope,label_raw,label_processed\n"
      "a,img/a_left.png,img/a_right.png,0,0,0,0,1,1\n"
      "b,,,0,0,0,0,1,1\n";
  EXPECT_EQ(
      Errors(text, kInputs, dir.string()),
      std::vector<std::string>{"m.csv:2: error: missing image 'img/a_right.png' (column 'right')"});
}

TEST(LabeledSetErrors, UnreadableFile) {
  LabeledSet set;
  std::vector<fis::Diagnostic> diagnostics;
  // A path that is not a folder is read as the manifest itself.
  EXPECT_FALSE(ReadLabeledSet("/nonexistent/set.csv", kInputs, &set, &diagnostics));
  ASSERT_EQ(diagnostics.size(), 1u);
  EXPECT_EQ(diagnostics[0].Header(),
            "/nonexistent/set.csv: error: cannot read the manifest (no such file)");
  // A folder is read through its manifest.csv.
  const std::filesystem::path dir = std::filesystem::path(TERRAFIS_BINARY_DIR) / "tuner_empty_set";
  std::filesystem::create_directories(dir);
  diagnostics.clear();
  EXPECT_FALSE(ReadLabeledSet(dir.string(), kInputs, &set, &diagnostics));
  ASSERT_EQ(diagnostics.size(), 1u);
  EXPECT_EQ(diagnostics[0].Header(),
            (dir / "manifest.csv").string() + ": error: cannot read the manifest (no such file)");
}

}  // namespace
}  // namespace terrafis::tuner
