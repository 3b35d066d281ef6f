#include <gtest/gtest.h>

#include "semap/base/error.hpp"
#include "semap/io/labels.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

LabelTable Table() {
  LabelTable t;
  t.names = {"a", "b", "c", "d"};
  t.timestamps = {1, 2, 3};
  t.lines = {2, 3, 4};
  t.probabilities.resize(3, 4);
  t.probabilities << 0.5f, 0.3f, 0.2f, 0.0f,  //
      0.1f, 0.6f, 0.2f, 0.1f,                 //
      0.4f, 0.4f, 0.1f, 0.1f;
  return t;  // sums: a 1.0, b 1.3, c 0.5, d 0.2
}

TEST(Preselect, TopNRankingAndRenormalization) {
  PreselectConfig config;
  config.top_n = 2;
  const Preselection s = Preselect(Table(), config);
  ASSERT_EQ(s.names, (std::vector<std::string>{"b", "a"}));
  ASSERT_EQ(s.ranking.size(), 4u);
  EXPECT_EQ(s.ranking[0].name, "b");
  EXPECT_NEAR(s.ranking[0].summed_probability, 1.3, 1e-6);
  EXPECT_FALSE(s.ranking[2].selected);
  // Row 0: b 0.3, a 0.5 -> 0.375, 0.625.
  EXPECT_NEAR(s.normalized(0, 0), 0.375, 1e-6);
  EXPECT_NEAR(s.normalized(0, 1), 0.625, 1e-6);
  for (int r = 0; r < 3; ++r) EXPECT_NEAR(s.normalized.row(r).sum(), 1.0, 1e-6);
}

TEST(Preselect, KeepAndDropLists) {
  PreselectConfig config;
  config.top_n = 2;
  config.keep = {"d"};
  config.drop = {"b"};
  const Preselection s = Preselect(Table(), config);
  ASSERT_EQ(s.names, (std::vector<std::string>{"a", "d"}));
  // Row 0: a 0.5, d 0.0 -> 1, 0.
  EXPECT_NEAR(s.normalized(0, 0), 1.0, 1e-6);
  EXPECT_NEAR(s.normalized(1, 1), 0.5, 1e-6);  // a 0.1, d 0.1
  config.keep = {"zebra"};
  EXPECT_THROW(Preselect(Table(), config), UsageError);
  config.keep = {};
  config.top_n = 0;
  EXPECT_THROW(Preselect(Table(), config), UsageError);
}

// The paper's manual "remove irrelevant labels" step from files: one name per
// line, '#' comments and blank lines skipped; drops win over keeps.
TEST(Preselect, KeepAndDropFiles) {
  test::TempDir dir("preselect_files");
  const std::string keep = dir / "keep.txt", drop = dir / "drop.txt";
  test::WriteText(keep, "# labels we care about\n\n  d  \nc\n");
  test::WriteText(drop, "b\r\nc\n");
  PreselectConfig config;
  config.top_n = 2;  // b, a
  config.keep_file = keep;
  EXPECT_EQ(Preselect(Table(), config).names, (std::vector<std::string>{"b", "a", "c", "d"}));
  config.drop_file = drop;
  EXPECT_EQ(Preselect(Table(), config).names, (std::vector<std::string>{"a", "d"}));
  // A flag's drop beats a file's keep.
  config.drop_file.clear();
  config.drop = {"d"};
  EXPECT_EQ(Preselect(Table(), config).names, (std::vector<std::string>{"b", "a", "c"}));

  test::WriteText(drop, "b\n# ok\nzebra\n");
  config.drop_file = drop;
  try {
    Preselect(Table(), config);
    FAIL() << "an unknown label in the drop file was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), drop);
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("zebra"), std::string::npos) << e.what();
  }
  config.drop_file = dir / "missing.txt";
  EXPECT_THROW(Preselect(Table(), config), InputError);
}

TEST(Preselect, ZeroRowStaysZero) {
  LabelTable t = Table();
  t.probabilities.row(1).setZero();
  PreselectConfig config;
  config.top_n = 2;
  const Preselection s = Preselect(t, config);
  EXPECT_EQ(s.normalized.row(1).sum(), 0.0f);
}

TEST(LabelsCsv, ReadsQuotedNames) {
  test::TempDir dir("labels");
  test::WriteText(dir / "l.csv", "timestamp,desk,\"file, cabinet\"\n1.0,0.25,0.75\n2.0,1,0\n");
  const LabelTable t = ReadLabelsCsv(dir / "l.csv");
  ASSERT_EQ(t.names.size(), 2u);
  EXPECT_EQ(t.names[1], "file, cabinet");
  EXPECT_FLOAT_EQ(t.probabilities(0, 1), 0.75f);
  EXPECT_EQ(t.lines[1], 3);
}

struct BadCsv {
  const char* text;
  int line;
  const char* words;
};

TEST(LabelsCsv, RejectsMalformedWithLine) {
  test::TempDir dir("labels_bad");
  const BadCsv cases[] = {
      {"time,a\n1,0.5\n", 1, "timestamp"},
      {"timestamp,a,a\n1,0.5,0.5\n", 1, "twice"},
      {"timestamp,a,b\n1,0.5,0.5\n2,0.5\n", 3, "expected 3 fields"},
      {"timestamp,a,b\n1,0.5,x\n", 2, "not a number"},
      {"timestamp,a,b\n1,nan,0.5\n", 2, "NaN"},
      {"timestamp,a,b\n1,-0.1,0.5\n", 2, "negative"},
      {"timestamp,a,b\n1,1.5,0.5\n", 2, "above 1"},
      {"timestamp,a,b\n2,0.5,0.5\n1,0.5,0.5\n", 3, "increase"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const std::string path = dir / ("bad" + std::to_string(i++) + ".csv");
    test::WriteText(path, c.text);
    try {
      ReadLabelsCsv(path);
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.words), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    }
  }
  test::WriteText(dir / "header_only.csv", "timestamp,a\n");
  EXPECT_THROW(ReadLabelsCsv(dir / "header_only.csv"), InputError);
}

TEST(LabelsCsv, MatchToFrames) {
  const LabelTable t = Table();
  const LabelTable m = MatchLabelsToFrames(t, "l.csv", {2.005, 0.99}, {0.99, 2.005, 3.0}, 0.02);
  EXPECT_FLOAT_EQ(m.probabilities(0, 1), 0.6f);
  EXPECT_FLOAT_EQ(m.probabilities(1, 0), 0.5f);
  // A frame with no row.
  EXPECT_THROW(MatchLabelsToFrames(t, "l.csv", {5.0}, {1, 2, 3, 5.0}, 0.02), InputError);
  // A row (t = 3) matching no color frame: reported with its line.
  try {
    MatchLabelsToFrames(t, "l.csv", {1.0}, {1.0, 2.0}, 0.02);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 4);
  }
}

TEST(FileNameOf, SafeReadableNames) {
  EXPECT_EQ(FileNameOf("file cabinet"), "file_cabinet");
  EXPECT_EQ(FileNameOf("a/b"), "a_b");
  EXPECT_EQ(FileNameOf(".."), "_.");
  EXPECT_EQ(FileNameOf("../../evil"), "_._.._evil");
  EXPECT_EQ(FileNameOf("\xD0\xBA\xD0\xBE\xD1\x82"), "\xD0\xBA\xD0\xBE\xD1\x82");  // "кот" stays readable
  EXPECT_EQ(FileNameOf("bad\xFF\xD0"), "bad__");                                   // invalid UTF-8
  EXPECT_EQ(FileNameOf(""), "label");
  EXPECT_EQ(FileNameOf(std::string(300, 'x')).size(), 100u);
}

TEST(FileNameOf, DifferentLabelsGetDifferentFiles) {
  const std::vector<std::string> names =
      LabelFileNames({"a/b", "a b", "a_b-2", "Chair", "chair", "\xD0\xBA\xD0\xBE\xD1\x82", "\xD0\xBF\xD1\x91\xD1\x81", ".hidden"});
  EXPECT_EQ(names, (std::vector<std::string>{"a_b", "a_b-2", "a_b-2-2", "Chair", "chair-2", "\xD0\xBA\xD0\xBE\xD1\x82",
                                             "\xD0\xBF\xD1\x91\xD1\x81", "_hidden"}));
  EXPECT_EQ(LabelFileNames({}).size(), 0u);
}

}  // namespace
}  // namespace semap
