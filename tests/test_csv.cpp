#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "semap/base/error.hpp"
#include "semap/io/csv.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

using Fields = std::vector<std::string>;

std::vector<Fields> FieldsOf(const std::string& text, CsvOptions options = {}) {
  std::vector<Fields> out;
  for (const CsvRecord& r : ParseCsv(text, "t.csv", options)) out.push_back(r.fields);
  return out;
}

TEST(Csv, SplitsPlainFieldsAndTrimsUnquotedBlanks) {
  EXPECT_EQ(FieldsOf("a,b,c\n 1 ,\t2,3 \n"), (std::vector<Fields>{{"a", "b", "c"}, {"1", "2", "3"}}));
}

TEST(Csv, QuotedFieldsKeepCommasQuotesBlanksAndLineBreaks) {
  const std::vector<CsvRecord> r =
      ParseCsv("timestamp,\"file, cabinet\",\"say \"\"hi\"\"\",\" pad \"\n1,\"two\nlines\",x,y\n2,a,b,c\n");
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].fields, (Fields{"timestamp", "file, cabinet", "say \"hi\"", " pad "}));
  EXPECT_EQ(r[1].fields, (Fields{"1", "two\nlines", "x", "y"}));
  // A record names the line where it starts; the next one comes after the break.
  EXPECT_EQ(r[1].line, 2);
  EXPECT_EQ(r[2].line, 4);
  EXPECT_EQ(FieldsOf("\"\",\"\"\"\"\n"), (std::vector<Fields>{{"", "\""}}));
}

TEST(Csv, CrlfAndByteOrderMark) {
  EXPECT_EQ(FieldsOf("\xEF\xBB\xBFx,y\r\n1,\"a\r\nb\"\r\n"), (std::vector<Fields>{{"x", "y"}, {"1", "a\nb"}}));
}

TEST(Csv, EmptyFieldsBlankLinesAndComments) {
  EXPECT_EQ(FieldsOf("a,,c\n,\n\n  \n#note,1\nx,\n"),
            (std::vector<Fields>{{"a", "", "c"}, {"", ""}, {"x", ""}}));
  EXPECT_EQ(FieldsOf("#note,1\n", CsvOptions{/*comments=*/false}), (std::vector<Fields>{{"#note", "1"}}));
  EXPECT_TRUE(ParseCsv("").empty());
  EXPECT_TRUE(ParseCsv("\n\r\n").empty());
}

TEST(Csv, MalformedQuotesNameFileAndLine) {
  try {
    ParseCsv("a,b\n1,\"never\nclosed\n", "q.csv");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(std::string(e.what()).find("q.csv:2:"), std::string::npos) << e.what();
  }
  try {
    ParseCsv("a,b\n\"x\"y,1\n", "q.csv");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(std::string(e.what()).find("field 1"), std::string::npos) << e.what();
  }
}

TEST(Csv, NumbersAreStrictWholeFieldAndFinite) {
  double v = 0;
  EXPECT_EQ(ParseNumber("0.25", &v), NumberStatus::kOk);
  EXPECT_EQ(v, 0.25);
  EXPECT_EQ(ParseNumber("-1e-3", &v), NumberStatus::kOk);
  EXPECT_EQ(v, -0.001);
  EXPECT_EQ(ParseNumber("+2", &v), NumberStatus::kOk);
  EXPECT_EQ(v, 2.0);
  EXPECT_EQ(ParseNumber(".5", &v), NumberStatus::kOk);
  EXPECT_EQ(v, 0.5);
  EXPECT_EQ(ParseNumber("", &v), NumberStatus::kEmpty);
  for (const char* bad : {"abc", "1.0x", "1,5", " 1", "1 ", "0x10", "--1", "+-1", "+", "1e", "e5"}) {
    EXPECT_EQ(ParseNumber(bad, &v), NumberStatus::kNotANumber) << bad;
  }
  EXPECT_EQ(ParseNumber("nan", &v), NumberStatus::kNotFinite);
  EXPECT_TRUE(std::isnan(v));
  EXPECT_EQ(ParseNumber("-inf", &v), NumberStatus::kNotFinite);
  EXPECT_EQ(v, -INFINITY);
  EXPECT_EQ(ParseNumber("1e999", &v), NumberStatus::kOutOfRange);
}

TEST(Csv, CsvNumberErrorsNameFileLineAndColumn) {
  const std::vector<CsvRecord> r = ParseCsv("h\n\n1.5,abc,,nan,1e999\n", "n.csv");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(CsvNumber("n.csv", r[1], 0, "x"), 1.5);
  const auto message = [&](size_t column) {
    try {
      CsvNumber("n.csv", r[1], column, "score");
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), 3);
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message(1).find("n.csv:3: score is not a number: 'abc' (column 2)"), std::string::npos) << message(1);
  EXPECT_NE(message(2).find("n.csv:3: score is empty"), std::string::npos) << message(2);
  EXPECT_NE(message(3).find("score is not finite: 'nan' (column 4)"), std::string::npos) << message(3);
  EXPECT_NE(message(4).find("score is out of range"), std::string::npos) << message(4);
  EXPECT_NE(message(9).find("score is empty"), std::string::npos) << message(9);  // missing column
}

TEST(Csv, FieldWriterQuotesOnlyWhatNeedsItAndReadsBack) {
  EXPECT_EQ(CsvField("chair"), "chair");
  EXPECT_EQ(CsvField("file cabinet"), "file cabinet");
  EXPECT_EQ(CsvField(""), "");
  EXPECT_EQ(CsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvField("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(CsvField(" pad"), "\" pad\"");
  EXPECT_EQ(CsvField("#1"), "\"#1\"");
  const Fields names = {"chair", "a,b", "say \"hi\"", " pad ", "#1", "two\nlines", "", "кот"};
  std::string line;
  for (const std::string& n : names) line += (line.empty() ? "" : ",") + CsvField(n);
  const std::vector<CsvRecord> back = ParseCsv(line + "\n");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].fields, names);
}

/// Column `column` of every record of the CSV file at `path` after the header.
Fields Column(const std::string& path, size_t column) {
  Fields out;
  const std::vector<CsvRecord> records = ParseCsv(test::ReadText(path), path);
  for (size_t i = 1; i < records.size(); ++i) out.push_back(records[i].fields.at(column));
  return out;
}

bool Has(const Fields& fields, const std::string& value) {
  return std::find(fields.begin(), fields.end(), value) != fields.end();
}

// A label name with a comma and quotes goes through labels.csv (hysteresis)
// and detections.csv (posts) into every CSV output, and reads back unchanged.
TEST(Csv, LabelWithCommaAndQuoteRoundTripsThroughMapOutputs) {
  const std::string name = "file, \"big\" cabinet";
  test::TempDir dir("csv_round_trip");
  const std::string seq = dir / "seq";
  test::WriteTinySequence(seq, 6);
  std::string labels = test::ReadText(seq + "/labels.csv");
  labels.replace(0, labels.find('\n'), "timestamp," + CsvField(name) + ",b,c");
  test::WriteText(seq + "/labels.csv", labels);
  std::string err;
  ASSERT_EQ(test::RunSemap("map " + seq + " --out " + (dir / "h") + " --poses groundtruth -q --th1 0.01 --th2 0.005",
                           nullptr, &err),
            0)
      << err;
  EXPECT_TRUE(Has(Column(dir / "h/labels/index.csv", 1), name));
  EXPECT_TRUE(Has(Column(dir / "h/labels_selected.csv", 0), name));
  const std::vector<CsvRecord> profile = ParseCsv(test::ReadText(dir / "h/profile.csv"));
  ASSERT_FALSE(profile.empty());
  EXPECT_TRUE(Has(profile[0].fields, name));
  EXPECT_TRUE(Has(profile[0].fields, name + " open"));

  // Posts: one box over the whole 32x24 image per frame, with an alternative.
  std::string detections = "timestamp,label,score,x_min,y_min,x_max,y_max,label2,score2\n";
  for (int i = 0; i < 6; ++i) {
    char row[64];
    std::snprintf(row, sizeof row, "%.6f,", 100.0 + i / 30.0);
    detections += row + CsvField(name) + ",0.9,0,0,32,24," + CsvField("b,\"c\"") + ",0.1\n";
  }
  test::WriteText(seq + "/detections.csv", detections);
  ASSERT_EQ(test::RunSemap("map " + seq + " --method posts --out " + (dir / "p") + " --poses groundtruth -q",
                           nullptr, &err),
            0)
      << err;
  const Fields post_labels = Column(dir / "p/posts.csv", 3);
  ASSERT_FALSE(post_labels.empty());
  EXPECT_TRUE(std::all_of(post_labels.begin(), post_labels.end(), [&](const std::string& l) { return l == name; }));
  EXPECT_TRUE(Has(Column(dir / "p/posts.csv", 9), "b,\"c\""));
  EXPECT_TRUE(Has(Column(dir / "p/labels/index.csv", 1), name));
}

}  // namespace
}  // namespace semap
