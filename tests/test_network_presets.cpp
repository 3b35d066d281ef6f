// Model presets (lib/semap/network/preset): every bundled preset loads and
// fills its kind's settings; preset files with mistakes name file and line;
// the wrong kind or an unknown name is a usage error; flags set after a preset
// override it.
#include <gtest/gtest.h>

#include "semap/base/error.hpp"
#include "semap/network/bundled.hpp"
#include "semap/network/class_names.hpp"
#include "semap/network/classifier.hpp"
#include "semap/network/detector.hpp"
#include "semap/network/preset.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

using Mean = std::array<double, 3>;

ClassifierConfig ClassifierFrom(const std::string& preset) {
  ClassifierConfig config;
  ApplyPreset(LoadPreset(preset), Settings(config), "classifier");
  return config;
}

DetectorConfig DetectorFrom(const std::string& preset) {
  DetectorConfig config;
  ApplyPreset(LoadPreset(preset), Settings(config), "detector");
  return config;
}

TEST(NetworkPresets, EveryBundledPresetLoadsAndFillsAValidConfig) {
  EXPECT_EQ(BundledNames(BundledKind::kPreset),
            (std::vector<std::string>{"googlenet", "mobilenet-ssd", "squeezenet1.0", "yolo-fastest-1.1",
                                      "yolo-fastest-1.1-xl", "yolov3-tiny", "yolov4-tiny"}));
  for (const std::string& name : BundledNames(BundledKind::kPreset)) {
    SCOPED_TRACE(name);
    const Preset preset = LoadPreset(name);
    EXPECT_EQ(preset.name, name);
    EXPECT_EQ(preset.source, "preset " + name);
    EXPECT_FALSE(preset.lines.empty());
    std::string classes;
    if (preset.kind == "classifier") {
      const ClassifierConfig config = ClassifierFrom(name);
      EXPECT_NO_THROW(Validate(config));
      classes = config.classes;
    } else {
      ASSERT_EQ(preset.kind, "detector");
      const DetectorConfig config = DetectorFrom(name);
      EXPECT_NO_THROW(Validate(config));
      classes = config.classes;
    }
    // Its class list is bundled too.
    EXPECT_FALSE(ReadNetworkClasses(classes).empty()) << classes;
  }
}

TEST(NetworkPresets, TheTestedPresetsHoldTheirModelsPreprocessing) {
  const ClassifierConfig squeezenet = ClassifierFrom("squeezenet1.0");
  EXPECT_EQ(squeezenet.preprocess.width, 227);
  EXPECT_EQ(squeezenet.preprocess.height, 227);
  EXPECT_EQ(squeezenet.preprocess.mean, (Mean{104, 117, 123}));
  EXPECT_EQ(squeezenet.preprocess.scale, 1.0);
  EXPECT_FALSE(squeezenet.preprocess.swap_rb);
  EXPECT_FALSE(squeezenet.preprocess.crop);
  EXPECT_EQ(squeezenet.softmax, SoftmaxMode::kAuto);
  EXPECT_EQ(squeezenet.classes, "imagenet-1k");

  for (const std::string name : {"yolo-fastest-1.1", "yolo-fastest-1.1-xl"}) {
    SCOPED_TRACE(name);
    const DetectorConfig yolo = DetectorFrom(name);
    EXPECT_EQ(yolo.preprocess.width, 320);
    EXPECT_EQ(yolo.preprocess.height, 320);
    EXPECT_EQ(yolo.preprocess.scale, 1.0 / 255);
    EXPECT_EQ(yolo.preprocess.mean, (Mean{0, 0, 0}));
    EXPECT_TRUE(yolo.preprocess.swap_rb);
    EXPECT_EQ(yolo.output, DetectorOutput::kYolo);
    EXPECT_EQ(yolo.conf, 0.25);
    EXPECT_EQ(yolo.nms, 0.45);
    EXPECT_FALSE(yolo.nms_per_class);
    EXPECT_EQ(yolo.classes, "coco-80");
  }

  const DetectorConfig ssd = DetectorFrom("mobilenet-ssd");
  EXPECT_EQ(ssd.preprocess.width, 300);
  EXPECT_EQ(ssd.preprocess.mean, (Mean{127.5, 127.5, 127.5}));
  EXPECT_EQ(ssd.preprocess.scale, 0.007843);
  EXPECT_EQ(ssd.output, DetectorOutput::kSsd);
  EXPECT_EQ(ssd.class_offset, 1);
  EXPECT_EQ(ssd.classes, "voc-20");
}

TEST(NetworkPresets, AFlagSetAfterThePresetOverridesIt) {
  ClassifierConfig config;
  const SettingTable table = Settings(config);
  ApplyPreset(LoadPreset("squeezenet1.0"), table, "classifier");
  SetFromText(*FindSetting(table, "size"), "64x48");
  SetFromText(*FindSetting(table, "classes"), "my.txt");
  EXPECT_EQ(config.preprocess.width, 64);
  EXPECT_EQ(config.preprocess.height, 48);
  EXPECT_EQ(config.classes, "my.txt");
  EXPECT_EQ(config.preprocess.mean, (Mean{104, 117, 123}));  // the rest stays the preset's
}

/// The InputError of applying preset file `text` to a classifier: "file:line".
std::string PresetFileError(const std::string& name, const std::string& text) {
  test::TempDir dir("network_preset_" + name);
  const std::string path = dir / (name + ".ini");
  test::WriteText(path, text);
  try {
    ClassifierConfig config;
    ApplyPreset(LoadPreset(path), Settings(config), "classifier");
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_EQ(std::string(e.what()).rfind(path + ":", 0), 0u) << e.what();
    return std::string(e.what()).substr(path.size());
  }
  return "no error";
}

TEST(NetworkPresets, MistakesInAPresetFileNameItsLine) {
  EXPECT_EQ(PresetFileError("good", "# mine\nkind = classifier\nsize = 64x64\n"), "no error");
  EXPECT_EQ(PresetFileError("unknown", "kind = classifier\nsize = 64x64\nbogus = 3\n").rfind(":3: ", 0), 0u);
  EXPECT_EQ(PresetFileError("detector_key", "kind = classifier\n\nconf = 0.5\n").rfind(":3: ", 0), 0u);
  EXPECT_EQ(PresetFileError("bad_value", "kind = classifier\nsize = 0x10\n").rfind(":2: ", 0), 0u);
  EXPECT_EQ(PresetFileError("out_of_range", "kind = classifier\nbatch = 0\n").rfind(":2: ", 0), 0u);
  EXPECT_EQ(PresetFileError("no_equals", "kind = classifier\nsize 64x64\n").rfind(":2: ", 0), 0u);
  EXPECT_EQ(PresetFileError("bad_kind", "kind = segmenter\n").rfind(":1: ", 0), 0u);
  EXPECT_NE(PresetFileError("no_kind", "size = 64x64\n"), "no error");
  EXPECT_NE(PresetFileError("empty", ""), "no error");
  const std::string missing = "/nonexistent/semap/mine.ini";
  try {
    LoadPreset(missing);
    ADD_FAILURE() << "loaded";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), missing);
  }
}

TEST(NetworkPresets, ADetectorPresetGivenToAClassifierIsAUsageError) {
  ClassifierConfig config;
  try {
    ApplyPreset(LoadPreset("yolo-fastest-1.1-xl"), Settings(config), "classifier", "--classifier-preset");
    FAIL() << "applied";
  } catch (const UsageError& e) {
    EXPECT_EQ(e.field(), "--classifier-preset");
    EXPECT_NE(std::string(e.what()).find("yolo-fastest-1.1-xl is a detector preset"), std::string::npos) << e.what();
  }
  EXPECT_EQ(config.preprocess.width, ClassifierConfig().preprocess.width);  // nothing was set
}

TEST(NetworkPresets, AnUnknownNameIsAUsageErrorListingTheKnownOnes) {
  try {
    LoadPreset("resnet50", "--detector-preset");
    FAIL() << "loaded";
  } catch (const UsageError& e) {
    EXPECT_EQ(e.field(), "--detector-preset");
    const std::string message = e.what();
    for (const std::string& name : BundledNames(BundledKind::kPreset)) {
      EXPECT_NE(message.find(name), std::string::npos) << name << " missing from: " << message;
    }
  }
}

}  // namespace
}  // namespace semap

namespace semap {
namespace {

// A preset is a dozen lines: a big file given as one is refused before it is read.
TEST(NetworkPresets, AFileOver64KBIsNotReadAsAPreset) {
  test::TempDir dir("network_preset_huge");
  const std::string big = dir / "big.ini";
  test::WriteText(big, "kind = detector\n" + std::string(70 * 1024, '#') + "\n");
  try {
    LoadPreset(big);
    FAIL() << "a 70 KB preset was read";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), big);
    EXPECT_NE(std::string(e.what()).find("64 KB"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace semap
