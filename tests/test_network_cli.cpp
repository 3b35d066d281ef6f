// semap classify / detect through the real binary. Offline, with two tiny
// ONNX networks whose outputs follow from the frame colours (test_util):
// the tables written, their markers, re-runs; then every bad input exits 1
// (runtime) or 2 (usage) with one stderr line naming the file or flag, and
// leaves every file under the test directory as it was. Cases that need a
// real network use ../shared/models and skip without it.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>

#include "semap/io/detections.hpp"
#include "semap/io/labels.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;

/// A tiny sequence (5 frames of 32x24, colour (B, G, R) = (40 i, 100, 200))
/// without labels.csv, and the two channel-mean networks with class lists.
class NetworkCliFiles {
 public:
  explicit NetworkCliFiles(const std::string& name) : root_(name) {
    test::WriteTinySequence(seq());
    fs::remove(seq() + "/labels.csv");
    test::WriteChannelMeanOnnx(root_ / "means.onnx");
    test::WriteChannelMeanYoloOnnx(root_ / "rows.onnx");
    test::WriteText(root_ / "channels.txt", "blue\ngreen\nred\n");
    test::WriteText(root_ / "box.txt", "box\n");
    // The preprocessing in --settings files, so a case can override one flag.
    test::WriteText(root_ / "classify.ini", "size = 8x8\nmean = 0\nscale = 0.00392156862745098\n");
    test::WriteText(root_ / "detect.ini", "size = 8x8\nswap-rb = false\n");
  }
  std::string operator/(const std::string& relative) const { return root_ / relative; }
  std::string root() const { return root_.path().string(); }
  std::string seq() const { return root_ / "seq"; }

  /// A valid classify run (blob = the image / 255, softmax auto) but for
  /// `extra` and the model and classes flags, when given.
  std::string Classify(const std::string& extra, const std::string& model_flags = "",
                       const std::string& classes_flag = "") const {
    return "classify " + seq() + Or(model_flags, " --model " + (*this / "means.onnx")) +
           Or(classes_flag, " --classes " + (*this / "channels.txt")) + " --settings " + (*this / "classify.ini") +
           " -q " + extra;
  }
  /// A valid detect run (no swap: rows [B, G, R, B, G, R] / 255) but for `extra` and the rest.
  std::string Detect(const std::string& extra, const std::string& model_flags = "",
                     const std::string& classes_flag = "") const {
    return "detect " + seq() + Or(model_flags, " --model " + (*this / "rows.onnx")) +
           Or(classes_flag, " --classes " + (*this / "box.txt")) + " --settings " + (*this / "detect.ini") + " -q " +
           extra;
  }

 private:
  /// " given", or `fallback` when nothing is given.
  static std::string Or(const std::string& given, const std::string& fallback) {
    return given.empty() ? fallback : " " + given;
  }

  test::TempDir root_;
};

/// Frame i scores (40 i, 100, 200) / 255, not a distribution: their softmax.
Eigen::MatrixXf SoftmaxOfFrameColours() {
  Eigen::MatrixXf p(5, 3);
  p << 0.214084f, 0.316880f, 0.469036f,  //
      0.241656f, 0.305763f, 0.452581f,   //
      0.271553f, 0.293709f, 0.434739f,   //
      0.303667f, 0.280760f, 0.415573f,   //
      0.337818f, 0.266991f, 0.395191f;
  return p;
}

TEST(NetworkCli, ClassifyWritesEachFramesSoftmaxAndReplacesOnlyItsOwnFile) {
  const NetworkCliFiles files("network_cli_classify");
  const std::string out = files / "labels.csv";
  std::string err;
  ASSERT_EQ(test::RunSemap(files.Classify("--out " + out), nullptr, &err), 0) << err;
  const LabelTable table = ReadLabelsCsv(out);
  EXPECT_EQ(table.names, (std::vector<std::string>{"blue", "green", "red"}));
  ASSERT_EQ(table.timestamps.size(), 5u);
  EXPECT_NEAR(table.timestamps[1], 100 + 1 / 30.0, 1e-6);
  EXPECT_LT((table.probabilities - SoftmaxOfFrameColours()).cwiseAbs().maxCoeff(), 1e-5f) << table.probabilities;
  EXPECT_TRUE(fs::exists(files / ".labels.csv.semap-output"));

  // Its own output is replaced; once edited, it is the user's.
  ASSERT_EQ(test::RunSemap(files.Classify("--out " + out + " --softmax off"), nullptr, &err), 0) << err;
  EXPECT_NEAR(ReadLabelsCsv(out).probabilities(0, 2), 200 / 255.0, 1e-5);
  test::WriteText(out, test::ReadText(out) + "\n");
  const std::string edited = test::ReadText(out);
  EXPECT_EQ(test::RunSemap(files.Classify("--out " + out), nullptr, &err), 2);
  EXPECT_NE(err.find("--out"), std::string::npos) << err;
  EXPECT_EQ(test::ReadText(out), edited);
}

// squeezenet1.0 sets mean 104,117,123, scale 1 and the classes imagenet-1k;
// the flags given replace those three, the rest (227x227) stays.
TEST(NetworkCli, FlagsGivenOverrideThePreset) {
  const NetworkCliFiles files("network_cli_preset");
  const std::string out = files / "labels.csv";
  std::string err;
  ASSERT_EQ(test::RunSemap("classify " + files.seq() + " --preset squeezenet1.0 --model " + (files / "means.onnx") +
                               " --classes " + (files / "channels.txt") +
                               " --mean 0 --scale 0.00392156862745098 -q --out " + out,
                           nullptr, &err),
            0)
      << err;
  const LabelTable table = ReadLabelsCsv(out);
  EXPECT_EQ(table.names, (std::vector<std::string>{"blue", "green", "red"}));
  // 1e-3: a float average over 227 x 227 values (with the preset's mean: > 0.1).
  EXPECT_LT((table.probabilities - SoftmaxOfFrameColours()).cwiseAbs().maxCoeff(), 1e-3f) << table.probabilities;
}

// Rows [B, G, R, B, G, R] / 255 = [cx, cy, w, h, objectness, score]: one box
// per frame of score 200/255, centre (32 B/255, 24 * 100/255), size
// (32 * 200/255, 24 B/255) px; frame 0 (B = 0) has no height and no box.
TEST(NetworkCli, DetectWritesTheDecodedClippedBoxes) {
  const NetworkCliFiles files("network_cli_detect");
  std::string err;
  ASSERT_EQ(test::RunSemap(files.Detect(""), nullptr, &err), 0) << err;
  Intrinsics intrinsics;
  intrinsics.width = 32;
  intrinsics.height = 24;
  const std::vector<DetectionRow> rows = ReadDetections(files.seq() + "/detections.csv", intrinsics);
  ASSERT_EQ(rows.size(), 4u);
  const std::vector<cv::Vec4f> expected = {
      {0, 7.5, 17.6, 11.3}, {0, 5.6, 22.6, 13.2}, {2.5, 3.8, 27.6, 15.1}, {7.5, 1.9, 32, 16.9}};
  for (size_t i = 0; i < rows.size(); ++i) {
    const BoxDetection& d = rows[i].detection;
    EXPECT_NEAR(rows[i].timestamp, 100 + (i + 1) / 30.0, 1e-6);
    EXPECT_EQ(d.label, "box");
    EXPECT_NEAR(d.score, 200 / 255.0, 1e-4);
    EXPECT_LT(cv::norm(cv::Vec4f(d.x_min, d.y_min, d.x_max, d.y_max) - expected[i], cv::NORM_INF), 1e-4) << i;
  }
  EXPECT_TRUE(fs::exists(files.seq() + "/.detections.csv.semap-output"));
  ASSERT_EQ(test::RunSemap(files.Detect("--conf 0.8"), nullptr, &err), 0) << err;
  EXPECT_TRUE(ReadDetections(files.seq() + "/detections.csv", intrinsics).empty());
}

struct BadRun {
  const char* name;
  std::function<std::string(const NetworkCliFiles&)> args;  ///< after "semap"; may write files first
  int exit_code;
  std::function<std::string(const NetworkCliFiles&)> names;  ///< the stderr line names this
};

/// Runs `bad` and checks the exit code, the one line on stderr, and that no
/// file under the test directory was added, removed or changed.
void ExpectRefused(const NetworkCliFiles& files, const BadRun& bad) {
  SCOPED_TRACE(bad.name);
  const std::string args = bad.args(files);
  const auto before = test::FileContents(files.root());
  std::string out, err;
  EXPECT_EQ(test::RunSemap(args, &out, &err), bad.exit_code) << err;
  EXPECT_EQ(err.rfind("semap: ", 0), 0u) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find(bad.names(files)), std::string::npos) << "'" << bad.names(files) << "' not in: " << err;
  EXPECT_EQ(test::FileContents(files.root()), before) << "files changed by semap " << args;
}

std::function<std::string(const NetworkCliFiles&)> Literal(const std::string& text) {
  return [text](const NetworkCliFiles&) { return text; };
}
std::function<std::string(const NetworkCliFiles&)> File(const std::string& relative) {
  return [relative](const NetworkCliFiles& f) { return f / relative; };
}

const BadRun kBadRuns[] = {
    {"missing model", [](const NetworkCliFiles& f) { return f.Classify("", "--model " + (f / "none.onnx")); }, 1,
     File("none.onnx")},
    {"garbage ONNX model",
     [](const NetworkCliFiles& f) {
       test::WriteText(f / "junk.onnx", "\x08\x07 not a network \xff\x01");
       return f.Classify("", "--model " + (f / "junk.onnx"));
     },
     1, File("junk.onnx")},
    {"garbage Caffe model",
     [](const NetworkCliFiles& f) {
       test::WriteText(f / "junk.caffemodel", "\x0a\x05junk\xff\x02");
       test::WriteText(f / "deploy.prototxt", "name: \"tiny\"\ninput: \"data\"\n");
       return f.Classify("", "--model " + (f / "junk.caffemodel") + " --config " + (f / "deploy.prototxt"));
     },
     1, File("junk.caffemodel")},
    {"missing config",
     [](const NetworkCliFiles& f) {
       test::WriteText(f / "junk.caffemodel", "\x0a\x05junk\xff\x02");
       return f.Classify("", "--model " + (f / "junk.caffemodel") + " --config " + (f / "none.prototxt"));
     },
     1, File("none.prototxt")},
    {"garbage Darknet model",
     [](const NetworkCliFiles& f) {
       test::WriteText(f / "junk.weights", "\x01\x02\x03\x04");
       test::WriteText(f / "junk.cfg", "[net]\nwidth=\n");
       return f.Detect("", "--model " + (f / "junk.weights") + " --config " + (f / "junk.cfg"));
     },
     1, File("junk.weights")},
    {"classes file longer than the output",
     [](const NetworkCliFiles& f) {
       test::WriteText(f / "ten.txt", "a\nb\nc\nd\ne\nf\ng\nh\ni\nj\n");
       return f.Classify("", "", "--classes " + (f / "ten.txt"));
     },
     1, File("ten.txt")},
    {"detector classes shorter than the rows",
     [](const NetworkCliFiles& f) { return f.Detect("", "", "--classes " + (f / "channels.txt")); }, 1,
     File("channels.txt")},
    {"missing classes file",
     [](const NetworkCliFiles& f) { return f.Classify("", "", "--classes " + (f / "none.txt")); }, 1, File("none.txt")},
    {"classes file with a blank line",
     [](const NetworkCliFiles& f) {
       test::WriteText(f / "gap.txt", "blue\n\ngreen\nred\n");
       return f.Classify("", "", "--classes " + (f / "gap.txt"));
     },
     1, [](const NetworkCliFiles& f) { return f / "gap.txt:2"; }},
    {"detect given a classifier",
     [](const NetworkCliFiles& f) { return f.Detect("", "--model " + (f / "means.onnx")); }, 1, File("means.onnx")},
    {"size 0x10", [](const NetworkCliFiles& f) { return f.Classify("--size 0x10"); }, 2, Literal("--size")},
    {"two-number mean", [](const NetworkCliFiles& f) { return f.Detect("--mean 1,2"); }, 2, Literal("--mean")},
    {"no classes",
     [](const NetworkCliFiles& f) { return "classify " + f.seq() + " --model " + (f / "means.onnx") + " -q"; }, 2,
     Literal("--classes")},
    {"no model", [](const NetworkCliFiles& f) { return "detect " + f.seq() + " --classes coco-80 -q"; }, 2,
     Literal("--model")},
    {"detector preset given to classify", [](const NetworkCliFiles& f) { return f.Classify("--preset yolov4-tiny"); },
     2, Literal("--preset")},
    {"unknown preset", [](const NetworkCliFiles& f) { return f.Detect("--preset yolov9"); }, 2, Literal("--preset")},
    {"unknown softmax mode", [](const NetworkCliFiles& f) { return f.Classify("--softmax maybe"); }, 2,
     Literal("--softmax")},
    {"--out is a user's file",
     [](const NetworkCliFiles& f) {
       test::WriteText(f / "mine.csv", "my notes\n");
       return f.Classify("--out " + (f / "mine.csv"));
     },
     2, File("mine.csv")},
    {"--out is another command's output",
     [](const NetworkCliFiles& f) { return f.Detect("--out " + f.seq() + "/labels.csv"); }, 2,
     [](const NetworkCliFiles& f) { return f.seq() + "/labels.csv"; }},
    {"missing sequence",
     [](const NetworkCliFiles& f) {
       return "classify " + (f / "none") + " --model " + (f / "means.onnx") + " --classes " + (f / "channels.txt") +
              " -q";
     },
     1, File("none")},
    // Last: it leaves a user's detections.csv in the sequence.
    {"the sequence's own detections.csv is a user's",
     [](const NetworkCliFiles& f) {
       test::WriteText(f.seq() + "/detections.csv", "timestamp,label,score,x_min,y_min,x_max,y_max\n");
       return f.Detect("");
     },
     2, [](const NetworkCliFiles& f) { return f.seq() + "/detections.csv"; }},
};

TEST(NetworkCli, BadInputFailsInOneLineAndTouchesNothing) {
  const NetworkCliFiles files("network_cli_bad");
  // The last cases need a classify result of the sequence.
  std::string err;
  ASSERT_EQ(test::RunSemap(files.Classify(""), nullptr, &err), 0) << err;
  for (const BadRun& bad : kBadRuns) ExpectRefused(files, bad);
}

// OpenCV parses a .prototxt with libprotobuf, which logs its parse error to
// stderr itself ("[libprotobuf ERROR ...]") before semap's line.
TEST(NetworkCli, AGarbagePrototxtFailsInOneLineToo) {
  const NetworkCliFiles files("network_cli_prototxt");
  ExpectRefused(files, {"garbage prototxt",
                        [](const NetworkCliFiles& f) {
                          test::WriteText(f / "junk.caffemodel", "\x0a\x05junk\xff\x02");
                          test::WriteText(f / "junk.prototxt", "layer { name: oops\n");
                          return f.Classify(
                              "", "--model " + (f / "junk.caffemodel") + " --config " + (f / "junk.prototxt"));
                        },
                        1, File("junk.caffemodel")});
}

TEST(NetworkCli, BadInputWithARealClassifier) {
  const std::string models = test::SharedModelsDir();
  if (models.empty()) GTEST_SKIP() << "../shared/models not available";
  const NetworkCliFiles files("network_cli_real");
  const std::string squeezenet = " --model " + models + "/squeezenet1.0/squeezenet1.0_dc_decoded_fp16.caffemodel" +
                                 " --config " + models + "/squeezenet1.0/SqueezeNet_deploy.prototxt";
  const BadRun runs[] = {
      {"ten classes for 1000 outputs",
       [&](const NetworkCliFiles& f) {
         test::WriteText(f / "ten.txt", "a\nb\nc\nd\ne\nf\ng\nh\ni\nj\n");
         return "classify " + f.seq() + " --preset squeezenet1.0" + squeezenet + " --classes " + (f / "ten.txt") +
                " -q";
       },
       1, File("ten.txt")},
      {"detect given SqueezeNet",
       [&](const NetworkCliFiles& f) {
         return "detect " + f.seq() + squeezenet + " --classes imagenet-1k --size 227x227 -q";
       },
       1, Literal("squeezenet1.0_dc_decoded_fp16.caffemodel")},
  };
  for (const BadRun& bad : runs) ExpectRefused(files, bad);
}

}  // namespace
}  // namespace semap
