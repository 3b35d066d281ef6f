// The real networks of ../shared/models through the library, against the
// outputs recorded beside them with OpenCV 4.6 (verify_*.txt): SqueezeNet
// v1.0's top-5 probabilities on four photos, and every box Yolo-Fastest 1.1
// and 1.1-XL found on three. Skipped when ../shared/models is absent.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <tuple>

#include "semap/network/classifier.hpp"
#include "semap/network/detector.hpp"
#include "semap/network/preset.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

struct RecordedClass {
  std::string name;
  int index = 0;
  double probability = 0;
};

struct RecordedTop5 {
  std::string image;  ///< file name in testimages/
  std::vector<RecordedClass> classes;
};

/// Lines "../testimages/dog.jpg: forward 15.9 ms, top-5: dogsled (537) 0.488; malamute (249) 0.110; ...".
std::vector<RecordedTop5> ReadRecordedTop5(const std::string& path) {
  std::vector<RecordedTop5> records;
  std::ifstream in(path);
  const std::regex line_re(R"(^\.\./testimages/(\S+): .*top-5: (.*)$)"), class_re(R"(([^;]+) \((\d+)\) ([0-9.]+))");
  std::string line;
  std::smatch m;
  while (std::getline(in, line)) {
    if (!std::regex_match(line, m, line_re)) continue;
    RecordedTop5 record{m[1], {}};
    const std::string list = m[2];
    for (std::sregex_iterator it(list.begin(), list.end(), class_re), end; it != end; ++it) {
      std::string name = (*it)[1];
      name.erase(0, name.find_first_not_of(' '));
      record.classes.push_back({name, std::stoi((*it)[2]), std::stod((*it)[3])});
    }
    records.push_back(record);
  }
  return records;
}

ClassifierConfig SqueezeNet(const std::string& models) {
  ClassifierConfig config;
  ApplyPreset(LoadPreset("squeezenet1.0"), Settings(config), "classifier");
  config.files = {models + "/squeezenet1.0/squeezenet1.0_dc_decoded_fp16.caffemodel",
                  models + "/squeezenet1.0/SqueezeNet_deploy.prototxt"};
  config.classes = models + "/squeezenet1.0/classification_classes_ILSVRC2012.txt";
  return config;
}

TEST(NetworkRealModels, SqueezeNetGivesTheRecordedTop5) {
  const std::string models = test::SharedModelsDir();
  if (models.empty()) GTEST_SKIP() << "../shared/models not available";
  const std::vector<RecordedTop5> records = ReadRecordedTop5(models + "/squeezenet1.0/verify_output_fp16.txt");
  ASSERT_EQ(records.size(), 4u);
  Classifier classifier(SqueezeNet(models));
  std::vector<cv::Mat> images;
  for (const RecordedTop5& record : records) {
    SCOPED_TRACE(record.image);
    ASSERT_EQ(record.classes.size(), 5u);
    images.push_back(cv::imread(models + "/testimages/" + record.image));
    ASSERT_FALSE(images.back().empty());
    const Eigen::MatrixXf p = classifier.Classify({images.back()});
    ASSERT_EQ(p.cols(), 1000);
    EXPECT_NEAR(p.sum(), 1.0, 1e-4);  // softmax applied: pool_final gives scores
    Eigen::Index top1 = 0;
    p.row(0).maxCoeff(&top1);
    EXPECT_EQ(top1, record.classes[0].index);
    for (const RecordedClass& c : record.classes) {
      EXPECT_EQ(classifier.names().at(c.index), c.name);
      EXPECT_NEAR(p(0, c.index), c.probability, 1e-3) << c.name;
    }
  }
  // One forward pass over all four: the same rows.
  Eigen::MatrixXf one_by_one(4, 1000);
  for (int i = 0; i < 4; ++i) one_by_one.row(i) = classifier.Classify({images[i]});
  EXPECT_LT((classifier.Classify(images) - one_by_one).cwiseAbs().maxCoeff(), 1e-5f);
}

struct RecordedBox {
  std::string label;
  double score = 0;
  cv::Rect2d box;  ///< x, y, w, h [px], as recorded (not clipped)
};

/// Per image: "../testimages/dog.jpg (768x576) forward ..., 3 detections:"
/// then "   dog            0.958 box(x,y,w,h)=[113, 188, 271, 347]" lines.
std::map<std::string, std::vector<RecordedBox>> ReadRecordedBoxes(const std::string& path) {
  std::map<std::string, std::vector<RecordedBox>> records;
  std::ifstream in(path);
  const std::regex image_re(R"(^\.\./testimages/(\S+) \(\d+x\d+\).*detections:$)"),
      box_re(R"(^\s+(\S+)\s+([0-9.]+) box\(x,y,w,h\)=\[(-?\d+), (-?\d+), (-?\d+), (-?\d+)\]$)");
  std::string line, image;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_match(line, m, image_re)) {
      image = m[1];
      records[image];
    } else if (std::regex_match(line, m, box_re) && !image.empty()) {
      records[image].push_back(
          {m[1], std::stod(m[2]), cv::Rect2d(std::stod(m[3]), std::stod(m[4]), std::stod(m[5]), std::stod(m[6]))});
    }
  }
  return records;
}

double IoU(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double overlap = (a & b).area();
  return overlap / (a.area() + b.area() - overlap);
}

/// Runs model `name` (its preset, Darknet's coco.names) on the recorded
/// images: the same number of boxes, each recorded box (clipped to the image)
/// found with the same label and IoU >= 0.5, and at least 90 % of them with
/// the same score. Not all: the recording suppressed overlaps on whole-pixel
/// boxes, semap on exact ones, and an IoU near the 0.45 threshold (dog.jpg's
/// bicycle and dog with the XL model) can then go either way, leaving another
/// bicycle box.
void ExpectTheRecordedBoxes(const std::string& models, const std::string& name) {
  const std::string dir = models + "/yolo-fastest-1.1/";
  const auto records = ReadRecordedBoxes(dir + "verify_" + name + ".txt");
  ASSERT_EQ(records.size(), 3u);
  DetectorConfig config;
  ApplyPreset(LoadPreset(name), Settings(config), "detector");
  config.files = {dir + name + ".weights", dir + name + ".cfg"};
  config.classes = dir + "coco.names";
  Detector detector(config);
  EXPECT_EQ(detector.output(), DetectorOutput::kYolo);
  int boxes = 0, same_score = 0;
  for (const auto& [image_name, recorded] : records) {
    SCOPED_TRACE(image_name);
    ASSERT_FALSE(recorded.empty());
    const cv::Mat image = cv::imread(models + "/testimages/" + image_name);
    ASSERT_FALSE(image.empty());
    const std::vector<BoxDetection> found = detector.Detect(image);
    const cv::Rect2d bounds(0, 0, image.cols, image.rows);
    for (const RecordedBox& r : recorded) {
      double best_iou = 0, best_score = -1;
      for (const BoxDetection& d : found) {
        if (d.label != r.label) continue;
        const double iou = IoU(r.box & bounds, cv::Rect2d(d.x_min, d.y_min, d.x_max - d.x_min, d.y_max - d.y_min));
        if (iou > best_iou) std::tie(best_iou, best_score) = std::make_pair(iou, d.score);
      }
      EXPECT_GE(best_iou, 0.5) << r.label << " " << r.score << " " << r.box;
      ++boxes;
      same_score += std::abs(best_score - r.score) <= 0.001;
    }
  }
  EXPECT_GE(same_score, 0.9 * boxes) << same_score << " of " << boxes << " recorded boxes have their recorded score";
}

TEST(NetworkRealModels, YoloFastest11FindsEveryRecordedBox) {
  const std::string models = test::SharedModelsDir();
  if (models.empty()) GTEST_SKIP() << "../shared/models not available";
  ExpectTheRecordedBoxes(models, "yolo-fastest-1.1");
}

TEST(NetworkRealModels, YoloFastest11XlFindsEveryRecordedBox) {
  const std::string models = test::SharedModelsDir();
  if (models.empty()) GTEST_SKIP() << "../shared/models not available";
  ExpectTheRecordedBoxes(models, "yolo-fastest-1.1-xl");
}

}  // namespace
}  // namespace semap
