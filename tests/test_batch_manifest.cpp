// The batch library without processes: manifest parsing (comments, blank
// lines, relative paths, sh quoting, bad lines named by number), folders of
// sequences, sh quoting round trips and the summary table's columns.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "semap/base/error.hpp"
#include "semap/batch/manifest.hpp"
#include "semap/batch/shell_words.hpp"
#include "semap/batch/summary_table.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;

TEST(BatchManifest, CommentsBlankLinesRelativePathsAndQuotedFlags) {
  const std::string text =
      "# runs of the paper\n"
      "\n"
      "seqs/a out/a\n"
      "   # an indented comment\n"
      "/data/b 'out/with space' --poses groundtruth --drop \"web site\"  # trailing comment\n"
      "seqs/c\\ d out/c --drop 'it'\\''s' --th1=0.5\r\n";
  const Manifest m = ParseManifest(text, "runs.txt", "/base/dir");
  ASSERT_EQ(m.entries.size(), 3u);
  EXPECT_EQ(m.entries[0].line, 3);
  EXPECT_EQ(m.entries[0].sequence, "seqs/a");
  EXPECT_EQ(m.entries[0].sequence_dir, "/base/dir/seqs/a");
  EXPECT_EQ(m.entries[0].out_dir, "/base/dir/out/a");
  EXPECT_TRUE(m.entries[0].map_args.empty());
  EXPECT_EQ(m.entries[1].line, 5);
  EXPECT_EQ(m.entries[1].sequence_dir, "/data/b");  // absolute stays
  EXPECT_EQ(m.entries[1].out_dir, "/base/dir/out/with space");
  EXPECT_EQ(m.entries[1].map_args, (std::vector<std::string>{"--poses", "groundtruth", "--drop", "web site"}));
  EXPECT_EQ(m.entries[2].line, 6);
  EXPECT_EQ(m.entries[2].sequence_dir, "/base/dir/seqs/c d");
  EXPECT_EQ(m.entries[2].map_args, (std::vector<std::string>{"--drop", "it's", "--th1=0.5"}));
  EXPECT_EQ(MapCommand(m.entries[1], "/bin/semap", {"-q"}),
            (std::vector<std::string>{"/bin/semap", "map", "/data/b", "--out", "/base/dir/out/with space", "-q",
                                      "--poses", "groundtruth", "--drop", "web site"}));
}

TEST(BatchManifest, ABadLineIsNamedByNumber) {
  struct Case {
    std::string text;
    int line;
    std::string says;
  };
  const std::vector<Case> cases = {
      {"a out/a\n\nonly-one-word\n", 3, "expected 'SEQ_DIR OUT_DIR"},
      {"a out/a\nb out/b --drop 'web site\n", 2, "unterminated ' quote"},
      {"# c\na out/a --out x\n", 2, "OUT_DIR is the second column"},
      {"a out/a\nb out/b extra --poses groundtruth\n", 2, "is not a flag"},
      {"a out/a\nb out/b\nc ./out/a/\n", 3, "is also line 1's"},
      {"a out/a \\\n", 1, "a backslash ends the line"},
  };
  for (const Case& c : cases) {
    try {
      ParseManifest(c.text, "runs.txt", "/base");
      ADD_FAILURE() << "no error for " << c.text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), c.line) << c.text;
      EXPECT_NE(std::string(e.what()).find("runs.txt:" + std::to_string(c.line) + ": "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(ParseManifest("# nothing\n\n", "runs.txt", "/base"), InputError);
  EXPECT_THROW(ParseManifest("", "runs.txt", "/base"), InputError);
}

TEST(BatchManifest, ReadsPathsRelativeToTheManifestsFolder) {
  test::TempDir dir("batch_manifest");
  fs::create_directories(dir.path() / "lists");
  test::WriteText(dir / "lists/runs.txt", "../seq out\n");
  const Manifest m = ReadManifest(dir / "lists/runs.txt");
  ASSERT_EQ(m.entries.size(), 1u);
  EXPECT_EQ(m.entries[0].sequence_dir, (dir.path() / "seq").lexically_normal().string());
  EXPECT_EQ(m.entries[0].out_dir, (dir.path() / "lists/out").string());
  EXPECT_THROW(ReadManifest(dir / "missing.txt"), InputError);
}

TEST(BatchManifest, AFolderOfSequencesSkipsHiddenFilesAndTheOutputRoot) {
  test::TempDir dir("batch_folder");
  for (const char* name : {"b", "a", ".hidden", "out"}) fs::create_directories(dir.path() / name);
  test::WriteText(dir / "notes.txt", "not a sequence");
  const Manifest m = ManifestOfFolder(dir.path().string(), dir / "out");
  ASSERT_EQ(m.entries.size(), 2u);
  EXPECT_EQ(fs::path(m.entries[0].sequence_dir).filename(), "a");
  EXPECT_EQ(m.entries[0].out_dir, dir / "out/a");
  EXPECT_EQ(m.entries[0].line, 0);
  EXPECT_EQ(fs::path(m.entries[1].sequence_dir).filename(), "b");
  test::TempDir empty("batch_folder_empty");
  EXPECT_THROW(ManifestOfFolder(empty.path().string(), empty / "out"), InputError);
}

TEST(ShellWords, QuotedWordsReadBackUnchanged) {
  const std::vector<std::string> words = {"plain", "with space", "it's", "", "$HOME", "a\"b", "back\\slash", "#x"};
  EXPECT_EQ(SplitShellWords(ShellCommand(words)), words);
  EXPECT_EQ(ShellQuote("out/a-1.5,x=y"), "out/a-1.5,x=y");
  EXPECT_EQ(ShellQuote("it's"), "'it'\\''s'");
  EXPECT_EQ(SplitShellWords("  a\t\"b \\\"c\\\" $d\"  "), (std::vector<std::string>{"a", "b \"c\" $d"}));
  EXPECT_TRUE(SplitShellWords("").empty());
  EXPECT_THROW(SplitShellWords("a \"b"), Error);
}

TEST(BatchSummary, ColumnsAndCells) {
  RunResult ok;
  ok.index = 1;
  ok.line = 3;
  ok.sequence = "seqs/a";
  ok.output = "out/a";
  ok.ok = true;
  ok.frames = 12;
  ok.seconds = 1.234;
  ok.frames_per_s = 9.75;
  ok.ate_rmse_m = 0.01234;
  ok.mean_iou = 0.5;
  ok.iou_per_class = {{"chair", 0.25}, {"table", 0.75}};
  ok.objects_per_label = {{"chair", 2}};
  RunResult failed;
  failed.index = 2;
  failed.line = 4;
  failed.sequence = "seqs/b";
  failed.output = "out/b";
  failed.error = "labels.csv:2: bad | value, really";
  RunResult no_gt = ok;
  no_gt.index = 3;
  no_gt.mean_iou.reset();
  no_gt.ate_rmse_m.reset();
  no_gt.iou_per_class.clear();
  no_gt.objects_per_label = {{"monitor", 1}};
  const SummaryTable table = MakeSummaryTable({ok, failed, no_gt});
  EXPECT_EQ(SummaryCsv(table).substr(0, SummaryCsv(table).find('\n')),
            "index,line,sequence,output,status,error,frames,seconds,frames_per_s,ate_rmse_m,mean_iou,iou_chair,"
            "iou_table,objects_chair,objects_monitor");
  ASSERT_EQ(table.rows.size(), 3u);
  EXPECT_EQ(table.rows[0], (std::vector<std::string>{"1", "3", "seqs/a", "out/a", "ok", "", "12", "1.23", "9.8",
                                                     "0.0123", "0.500", "0.250", "0.750", "2", "0"}));
  EXPECT_EQ(table.rows[1], (std::vector<std::string>{"2", "4", "seqs/b", "out/b", "failed", failed.error, "", "", "",
                                                     "", "", "", "", "", ""}));
  EXPECT_EQ(table.rows[2][10], "");  // no ground truth: no IoU
  EXPECT_EQ(table.rows[2][13], "0");
  EXPECT_EQ(table.rows[2][14], "1");
  // The error's comma is quoted in the CSV, its bar escaped in the Markdown.
  EXPECT_NE(SummaryCsv(table).find("\"labels.csv:2: bad | value, really\""), std::string::npos);
  const std::string md = SummaryMarkdown(table);
  EXPECT_EQ(md.rfind("| index | line | sequence |", 0), 0u);
  EXPECT_NE(md.find("bad \\| value"), std::string::npos);
  EXPECT_EQ(std::count(md.begin(), md.end(), '\n'), 5);
  EXPECT_EQ(MakeSummaryTable({}).columns.size(), 11u);
}

}  // namespace
}  // namespace semap
