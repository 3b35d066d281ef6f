// Reliability through the real binary: semap never replaces what it did not
// write, never hangs, never loses a label, never reports an empty or absurd
// result as a success, and says what is wrong in one line naming the file
// (and line). Every case also checks that no input or unrelated file was
// touched and that no result or staging directory was left.
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "test_util.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;

/// Every file under `dir` (but `skip`) with its content; links by target.
std::map<std::string, std::string> Snapshot(const fs::path& dir, const fs::path& skip = {}) {
  std::map<std::string, std::string> files;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it) {
    const fs::file_status status = it->symlink_status();  // links are not followed (loops)
    if ((!skip.empty() && it->path() == skip) || fs::is_symlink(status)) it.disable_recursion_pending();
    if (!skip.empty() && it->path() == skip) continue;
    const std::string rel = it->path().lexically_relative(dir).string();
    if (fs::is_symlink(status)) {
      files[rel] = "link:" + fs::read_symlink(it->path()).string();
    } else if (fs::is_regular_file(status)) {
      files[rel] = test::ReadText(it->path().string());
    } else if (!fs::is_directory(status)) {
      files[rel] = "special";
    }
  }
  return files;
}

bool HasStaging(const fs::path& dir) {
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it) {
    if (it->path().filename().string().find(".partial-") != std::string::npos) return true;
  }
  return false;
}

/// Replaces `from` by `to` in the file (once).
void Edit(const std::string& path, const std::string& from, const std::string& to) {
  std::string text = test::ReadText(path);
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << path << " has no '" << from << "'";
  text.replace(at, from.size(), to);
  test::WriteText(path, text);
}

struct Case {
  const char* name;
  /// Damages the sequence `seq` (and may set up other files in `root`);
  /// returns the arguments after "semap".
  std::function<std::string(const std::string& seq, const std::string& root)> setup;
  int exit_code;
  const char* names;  ///< the message names this (relative to root; "" = nothing)
  const char* words;  ///< and says this
};

std::string Map(const std::string& seq, const std::string& root, const std::string& extra = "") {
  return "map " + seq + " --out " + root + "/out --poses groundtruth -q " + extra;
}

// One case per defect a hostile but realistic user found; each fails
// cleanly: the exit code, one line naming the file, nothing touched.
TEST(CliReliability, EveryBadInputFailsCleanlyAndTouchesNothing) {
  const std::vector<Case> cases = {
      // Outputs: only what semap can prove it wrote is replaced.
      {"--out is the input sequence", [](auto& seq, auto&) { return "map " + seq + " --out " + seq + " --poses groundtruth -q"; },
       2, "seq", "is the input"},
      {"--out inside the input", [](auto& seq, auto&) { return "map " + seq + " --out " + seq + "/out --poses groundtruth -q"; },
       2, "seq", "lies inside the input"},
      {"--out contains the input", [](auto& seq, auto& root) { return "map " + seq + " --out " + root + " --poses groundtruth -q"; },
       2, "seq", "contains the input"},
      {"--out holds a stray summary.json and the user's files",
       [](auto& seq, auto& root) {
         test::WriteText(root + "/out/summary.json", "{}");
         test::WriteText(root + "/out/thesis.tex", "years of work");
         return Map(seq, root);
       },
       2, "out", "no .semap-output marker"},
      {"--out is a semap result the user added a file to",
       [](auto& seq, auto& root) {
         test::WriteText(root + "/out/.semap-output", "semap-output 1\ncommand map\nfile map.pcd\n");
         test::WriteText(root + "/out/map.pcd", "x");
         test::WriteText(root + "/out/notes.txt", "mine");
         return Map(seq, root);
       },
       2, "out", "notes.txt, which semap did not write"},
      {"--out is a synthetic sequence (another command's result)",
       [](auto& seq, auto& root) {
         test::WriteText(root + "/out/.semap-output", "semap-output 1\ncommand synth\nfile rgb.txt\n");
         test::WriteText(root + "/out/rgb.txt", "# frames\n");
         return Map(seq, root);
       },
       2, "out", "result of 'semap synth'"},
      {"--out is a file", [](auto& seq, auto& root) { test::WriteText(root + "/out", "data"); return Map(seq, root); },
       2, "out", "not a directory"},
      {"--out is the --labels file's folder",
       [](auto& seq, auto& root) {
         fs::create_directories(root + "/lab");
         fs::copy_file(seq + "/labels.csv", root + "/lab/labels.csv");
         return "map " + seq + " --out " + root + "/lab --labels " + root + "/lab/labels.csv --poses groundtruth -q";
       },
       2, "lab/labels.csv", "which this command reads"},
      {"grid --out is the map it reads",
       [](auto& seq, auto& root) {
         EXPECT_EQ(test::RunSemap(Map(seq, root)), 0);
         return "grid " + root + "/out --out " + root + "/out -q";
       },
       2, "out", "which this command reads"},
      {"synth into a folder of the user's",
       [](auto&, auto& root) {
         test::WriteText(root + "/mine/paper.txt", "draft");
         return "synth " + root + "/mine --frames 2 --size 32x24 -q";
       },
       2, "mine", "refusing to replace"},
      {"render --out over the user's picture",
       [](auto& seq, auto& root) {
         EXPECT_EQ(test::RunSemap(Map(seq, root)), 0);
         test::WriteText(root + "/figure.png", "the user's figure");
         return "render " + root + "/out --out " + root + "/figure.png -q";
       },
       2, "figure.png", "semap render did not write it"},
      {"eval trajectory --json over the user's file",
       [](auto& seq, auto& root) {
         test::WriteText(root + "/ate.json", "{\"mine\": 1}\n");
         return "eval trajectory --est " + seq + "/groundtruth.txt --gt " + seq + "/groundtruth.txt --json " + root +
                "/ate.json";
       },
       2, "ate.json", "semap eval trajectory did not write it"},
      {"eval semantic --json over the user's file (refused before any work)",
       [](auto& seq, auto& root) {
         test::WriteText(root + "/iou.json", "{\"mine\": 1}\n");
         return "eval semantic --pred " + root + "/nothing --gt " + seq + " --json " + root + "/iou.json";
       },
       2, "iou.json", "semap eval semantic did not write it"},
      {"eval objects --json over the user's file (refused before any work)",
       [](auto& seq, auto& root) {
         test::WriteText(root + "/objects.json", "{\"mine\": 1}\n");
         return "eval objects --pred " + root + "/nothing --gt " + seq + " --json " + root + "/objects.json";
       },
       2, "objects.json", "semap eval objects did not write it"},
      {"a live run writes the same --out",
       [](auto& seq, auto& root) {
         // A staging directory whose flock is held: what a running semap has.
         fs::create_directories(root + "/out.partial-1");
         return "map " + seq + " --out " + root + "/out --poses groundtruth -q";
       },
       1, "out", "another semap run (pid 1)"},
      // Loops and allocations are bounded before they start.
      {"a camera 1e8 m from the origin", [](auto& seq, auto& root) {
         Edit(seq + "/groundtruth.txt", "100.000000 0.000", "100.000000 100000000");
         return Map(seq, root, "--method posts");
       },
       1, "seq/groundtruth.txt:2", "1e+08 m from the origin"},
      {"a camera at tx = 1e30", [](auto& seq, auto& root) {
         Edit(seq + "/groundtruth.txt", "100.033333 0.010", "100.033333 1e30");
         return Map(seq, root);
       },
       1, "seq/groundtruth.txt:3", "1e+30 m from the origin"},
      {"a 7-Scenes pose 1e9 m away",
       [](auto& seq, auto& root) {
         const std::string scenes = root + "/scenes";
         fs::create_directories(scenes);
         fs::copy_file(seq + "/rgb/000000.png", scenes + "/frame-000000.color.png");
         fs::copy_file(seq + "/depth/000000.png", scenes + "/frame-000000.depth.png");
         test::WriteText(scenes + "/frame-000000.pose.txt", "1 0 0 1e9\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
         return "map " + scenes + " --out " + root + "/out --poses groundtruth -q --camera default --width 32 --height 24 --cx 15.5 --cy 11.5";
       },
       1, "scenes/frame-000000.pose.txt:4", "from the origin"},
      {"a FIFO given as an image",
       [](auto& seq, auto& root) {
         fs::remove(seq + "/rgb/000002.png");
         EXPECT_EQ(::mkfifo((seq + "/rgb/000002.png").c_str(), 0644), 0);
         return Map(seq, root);
       },
       1, "seq/rgb.txt:4", "not a regular file"},
      {"a FIFO given as labels.csv",
       [](auto& seq, auto& root) {
         EXPECT_EQ(::mkfifo((root + "/fifo.csv").c_str(), 0644), 0);
         return Map(seq, root, "--labels " + root + "/fifo.csv");
       },
       1, "fifo.csv", "not a regular file"},
      {"a FIFO as the objects.json semap query reads",
       [](auto&, auto& root) {
         fs::create_directories(root + "/q");
         EXPECT_EQ(::mkfifo((root + "/q/objects.json").c_str(), 0644), 0);
         return "query " + root + "/q";
       },
       1, "q/objects.json", "not a regular file (a FIFO or device?), not an objects file"},
      {"synth --frames 1000000000", [](auto&, auto& root) { return "synth " + root + "/big --frames 1000000000 -q"; },
       2, "", "--frames: must be in [1, 100000]"},
      {"grid at 1e-6 m per cell",
       [](auto& seq, auto& root) {
         EXPECT_EQ(test::RunSemap(Map(seq, root)), 0);
         return "grid " + root + "/out --out " + root + "/grid --resolution 1e-6 -q";
       },
       2, "", "--resolution"},
      // Wrong results are not a success.
      {"camera.yaml without fx", [](auto& seq, auto& root) { Edit(seq + "/camera.yaml", "fx: 25.6\n", ""); return Map(seq, root); },
       1, "seq/camera.yaml", "gives no fx"},
      {"--fx 1e-300", [](auto& seq, auto& root) { return Map(seq, root, "--fx 1e-300"); }, 2, "", "--fx"},
      {"--depth-scale 1e-300", [](auto& seq, auto& root) { return Map(seq, root, "--depth-scale 1e-300"); }, 2, "",
       "--depth-scale"},
      {"all-zero depth",
       [](auto& seq, auto& root) {
         for (int i = 0; i < 6; ++i) {
           char name[32];
           std::snprintf(name, sizeof name, "/depth/%06d.png", i);
           cv::imwrite(seq + name, cv::Mat(24, 32, CV_16UC1, cv::Scalar(0)));
         }
         return Map(seq, root);
       },
       1, "seq", "the map is empty"},
      {"a groundtruth.txt with only its header",
       [](auto& seq, auto& root) {
         test::WriteText(seq + "/groundtruth.txt", "# timestamp tx ty tz qx qy qz qw\n");
         return Map(seq, root);
       },
       1, "seq/groundtruth.txt", "has no poses"},
      {"every ICP frame fails",
       [](auto& seq, auto& root) {
         return "map " + seq + " --out " + root + "/out -q --min-valid-pixels 100000";
       },
       1, "seq", "no frame was integrated: registration failed"},
      // Messages name the list file and line, and quote only what is safe.
      {"a link loop as an image",
       [](auto& seq, auto& root) {
         fs::remove(seq + "/depth/000001.png");
         fs::create_symlink("000001.png", seq + "/depth/000001.png");
         return Map(seq, root);
       },
       1, "seq/depth.txt:3", "symbolic links"},
      {"a 50 MB path in rgb.txt",
       [](auto& seq, auto& root) {
         Edit(seq + "/rgb.txt", "rgb/000001.png", "rgb/" + std::string(50 << 20, 'x') + ".png");
         return Map(seq, root);
       },
       1, "seq/rgb.txt:3", "xxx..."},
      {"a PNG with a CRC error",
       [](auto& seq, auto& root) {
         std::string png = test::ReadText(seq + "/rgb/000003.png");
         png[18] = static_cast<char>(png[18] ^ 0x55);  // the image width, in the IHDR chunk
         test::WriteText(seq + "/rgb/000003.png", png);
         return Map(seq, root);
       },
       1, "seq/rgb/000003.png", "CRC error"},
      {"a truncated PNG",
       [](auto& seq, auto& root) {
         const std::string png = test::ReadText(seq + "/depth/000004.png");
         test::WriteText(seq + "/depth/000004.png", png.substr(0, png.size() - 20));
         return Map(seq, root);
       },
       1, "seq/depth/000004.png", "truncated"},
      {"a UTF-16 labels.csv",
       [](auto& seq, auto& root) {
         test::WriteText(seq + "/labels.csv", std::string("\xFF\xFEt\0i\0", 6));
         return Map(seq, root);
       },
       1, "seq/labels.csv:1", "UTF-16"},
      {"a garbage --config",
       [](auto& seq, auto& root) {
         test::WriteText(root + "/garbage.ini", std::string("voxel = 0.01\n\x01\x02\xFF\xFE=\x1B[31mred\n"));
         return Map(seq, root, "--config " + root + "/garbage.ini");
       },
       2, "garbage.ini:2", "unknown option '????"},
      {"a folder as --config",
       [](auto& seq, auto& root) {
         fs::create_directories(root + "/conf.d");
         return Map(seq, root, "--config " + root + "/conf.d");
       },
       2, "conf.d", "is a directory"},
      {"a misspelt --config key",
       [](auto& seq, auto& root) {
         test::WriteText(root + "/typo.ini", "# mine\nvoxel = 0.02\nvoxell = 0.01\n");
         return Map(seq, root, "--config " + root + "/typo.ini");
       },
       2, "typo.ini:3", "unknown option 'voxell'"},
      {"a bad value in --config",
       [](auto& seq, auto& root) {
         test::WriteText(root + "/value.ini", "top-n = many\n");
         return Map(seq, root, "--config " + root + "/value.ini");
       },
       2, "value.ini:1", "top-n"},
  };
  int i = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    test::TempDir dir("cli_reliability_" + std::to_string(i++));
    const std::string root = dir.path().string(), seq = root + "/seq";
    test::WriteTinySequence(seq, 6);
    int lock_fd = -1;
    const std::string args = c.setup(seq, root);
    if (fs::exists(root + "/out.partial-1")) {
      lock_fd = ::open((root + "/out.partial-1").c_str(), O_RDONLY | O_DIRECTORY);
      ASSERT_EQ(::flock(lock_fd, LOCK_EX | LOCK_NB), 0);
    }
    const auto before = Snapshot(root);
    std::string err;
    const auto start = std::chrono::steady_clock::now();
    EXPECT_EQ(test::RunSemap(args, nullptr, &err), c.exit_code) << err.substr(0, 1000);
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(20)) << "it took this long to fail";
    if (lock_fd >= 0) ::close(lock_fd);
    EXPECT_EQ(err.rfind("semap: ", 0), 0u) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_LT(err.size(), 1000u) << err.substr(0, 1000);
    if (c.names[0]) EXPECT_NE(err.find(root + "/" + c.names), std::string::npos) << err.substr(0, 1000);
    EXPECT_NE(err.find(c.words), std::string::npos) << err.substr(0, 1000);
    EXPECT_EQ(Snapshot(root), before) << "an input or a user's file was touched";
    EXPECT_FALSE(HasStaging(root) && lock_fd < 0) << "a staging directory was left";
  }
}

// A single output file (render's picture, eval's --json) is written with a
// marker beside it: the same command may replace it, as long as it still
// holds what semap wrote; another command, or an edited file, is refused.
TEST(CliReliability, SingleOutputFilesAreReplacedOnlyWhileSemapWroteThem) {
  test::TempDir dir("cli_reliability_owned");
  const std::string root = dir.path().string(), seq = root + "/seq";
  test::WriteTinySequence(seq, 6);
  ASSERT_EQ(test::RunSemap(Map(seq, root)), 0);
  const std::string render = "render " + root + "/out -q --out " + root + "/top.png";
  ASSERT_EQ(test::RunSemap(render), 0);
  EXPECT_FALSE(cv::imread(root + "/top.png").empty());
  EXPECT_TRUE(fs::exists(root + "/.top.png.semap-output"));
  EXPECT_EQ(test::RunSemap(render + " --view front"), 0);  // its own picture: replaced
  const std::string eval = "eval trajectory --est " + seq + "/groundtruth.txt --gt " + seq + "/groundtruth.txt --json ";
  ASSERT_EQ(test::RunSemap(eval + root + "/ate.json"), 0);
  EXPECT_EQ(nlohmann::json::parse(test::ReadText(root + "/ate.json"))["associated"], 6);
  EXPECT_EQ(test::RunSemap(eval + root + "/ate.json"), 0);
  std::string err;
  // Another command's file: refused, kept.
  const std::string ate = test::ReadText(root + "/ate.json");
  EXPECT_EQ(test::RunSemap("eval semantic --pred " + root + "/out --gt " + seq + " --json " + root + "/ate.json",
                           nullptr, &err), 2);
  EXPECT_NE(err.find("was written by semap eval trajectory, not semap eval semantic"), std::string::npos) << err;
  EXPECT_EQ(test::ReadText(root + "/ate.json"), ate);
  // Edited by the user since: refused, kept.
  test::WriteText(root + "/top.png", test::ReadText(root + "/top.png") + "a note");
  const std::string edited = test::ReadText(root + "/top.png");
  EXPECT_EQ(test::RunSemap(render, nullptr, &err), 2);
  EXPECT_NE(err.find("was changed since semap render wrote it"), std::string::npos) << err;
  EXPECT_EQ(test::ReadText(root + "/top.png"), edited);
}

// --max-range 1e5 (100 km) costs no more than the map's extent.
TEST(CliReliability, AHugeBeamRangeIsBoundedByTheMap) {
  test::TempDir dir("cli_max_range");
  const std::string seq = dir / "seq";
  test::WriteTinySequence(seq, 6);
  const auto start = std::chrono::steady_clock::now();
  test::WriteText(seq + "/det.csv", "timestamp,label,score,x_min,y_min,x_max,y_max\n100.0,box,0.9,4,4,20,16\n");
  std::string err;
  EXPECT_EQ(test::RunSemap("map " + seq + " --method posts --detections " + seq + "/det.csv --out " + (dir / "o") +
                               " --poses groundtruth -q --max-range 1e5",
                           nullptr, &err),
            0)
      << err;
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
  const auto summary = nlohmann::json::parse(test::ReadText(dir / "o/summary.json"));
  EXPECT_GT(summary["posts"]["beams_cast"].get<int>(), 0);
}

// Labels whose names make the same file name keep their own files, listed in
// labels/index.csv; none is hidden or outside labels/.
TEST(CliReliability, EveryLabelKeepsItsOwnFile) {
  test::TempDir dir("cli_label_files");
  const std::string seq = dir / "seq";
  test::WriteTinySequence(seq, 6);
  const std::vector<std::string> labels = {"a/b", "a b", "\xD0\xBA\xD0\xBE\xD1\x82", "\xD0\xBF\xD1\x91\xD1\x81",
                                           "../../evil"};
  Edit(seq + "/labels.csv", "timestamp,a,b,c", "timestamp,a/b,a b,\xD0\xBA\xD0\xBE\xD1\x82,\xD0\xBF\xD1\x91\xD1\x81,../../evil");
  std::string text = test::ReadText(seq + "/labels.csv"), fixed;
  std::istringstream lines(text);
  std::string line;
  for (std::getline(lines, line), fixed = line + "\n"; std::getline(lines, line);) fixed += line + ",0.2,0.2\n";
  test::WriteText(seq + "/labels.csv", fixed);
  std::string err;
  ASSERT_EQ(test::RunSemap("map " + seq + " --out " + (dir / "o") + " --poses groundtruth -q --th1 0.01 --th2 0.005",
                           nullptr, &err),
            0)
      << err;
  const auto summary = nlohmann::json::parse(test::ReadText(dir / "o/summary.json"));
  std::set<std::string> files;
  for (const auto& entry : summary["labels"]) {
    const std::string file = entry["file"];
    EXPECT_TRUE(files.insert(file).second) << "two labels share " << file;
    EXPECT_EQ(file.rfind("labels/", 0), 0u) << file;
    EXPECT_NE(fs::path(file).filename().string()[0], '.') << file;
    EXPECT_GT(entry["points"].get<int>(), 0) << entry["label"];
    EXPECT_TRUE(fs::exists(dir / ("o/" + file))) << file;
  }
  EXPECT_EQ(files.size(), labels.size());
  const std::string index = test::ReadText(dir / "o/labels/index.csv");
  // "a b" ranks first (larger summed probability), so it claims a_b.
  EXPECT_NE(index.find(",a b,labels/a_b.pcd,"), std::string::npos) << index;
  EXPECT_NE(index.find(",a/b,labels/a_b-2.pcd,"), std::string::npos) << index;
  EXPECT_NE(index.find("../../evil,labels/_._.._evil.pcd"), std::string::npos) << index;
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), {}), 2) << "a file escaped the output";
}

// camera.yaml that gives every key: no note; the intrinsics used are in
// summary.json either way.
TEST(CliReliability, TheIntrinsicsUsedAreRecorded) {
  test::TempDir dir("cli_intrinsics");
  const std::string seq = dir / "seq";
  test::WriteTinySequence(seq, 4);
  std::string err;
  ASSERT_EQ(test::RunSemap("map " + seq + " --out " + (dir / "a") + " --poses groundtruth", nullptr, &err), 0) << err;
  EXPECT_EQ(err.find("note"), std::string::npos) << err;
  auto summary = nlohmann::json::parse(test::ReadText(dir / "a/summary.json"));
  EXPECT_EQ(summary["camera"]["source"], "camera.yaml");
  EXPECT_EQ(summary["camera"]["fx"], 25.6);
  Edit(seq + "/camera.yaml", "depth_scale: 5000\n", "preset: fr1\n");
  ASSERT_EQ(test::RunSemap("map " + seq + " --out " + (dir / "b") + " --poses groundtruth", nullptr, &err), 0) << err;
  EXPECT_NE(err.find("semap: note: intrinsics from camera.yaml (depth_scale from preset fr1)"), std::string::npos) << err;
  summary = nlohmann::json::parse(test::ReadText(dir / "b/summary.json"));
  EXPECT_EQ(summary["camera"]["source"], "camera.yaml (depth_scale from preset fr1)");
  EXPECT_EQ(summary["camera"]["depth_scale"], 5000.0);
}

}  // namespace
}  // namespace semap
