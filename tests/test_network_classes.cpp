// A network's class list (lib/semap/network/class_names): label names from
// class lines ("tench, Tinca tinca" -> "tench"), duplicates made unique with
// their class index, classes files with blank lines, and the bundled lists.
#include <gtest/gtest.h>

#include <set>
#include <sstream>

#include "semap/base/error.hpp"
#include "semap/network/class_names.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

using Names = std::vector<std::string>;

TEST(NetworkClassNames, TheTextBeforeTheFirstCommaNamesTheClass) {
  EXPECT_EQ(ClassNames({"tench, Tinca tinca", "goldfish, Carassius auratus", "person", "  traffic light  , x"}),
            (Names{"tench", "goldfish", "person", "traffic light"}));
  EXPECT_EQ(ClassNames({", nameless", "b"}), (Names{"class 0", "b"}));
  EXPECT_EQ(ClassNames({}), Names{});
}

TEST(NetworkClassNames, EveryOccurrenceOfADuplicateGetsItsIndex) {
  EXPECT_EQ(ClassNames({"crane", "bird", "crane, a machine", "maillot", "maillot, tank suit"}),
            (Names{"crane 0", "bird", "crane 2", "maillot 3", "maillot 4"}));
}

// The header comment promises one name per labels.csv column; ReadLabelsCsv
// rejects a header with a repeated name, so semap map could not read the
// labels.csv of such a class list.
TEST(NetworkClassNames, ADisambiguatedNameNeverCollidesWithAnotherClass) {
  const Names names = ClassNames({"a", "a", "a 1"});
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size())
      << names[0] << " | " << names[1] << " | " << names[2];
}

TEST(NetworkClassNames, ImageNetHasItsTwoCranesAndTwoMaillotsApart) {
  const Names names = ClassNames(ReadNetworkClasses("imagenet-1k"));
  ASSERT_EQ(names.size(), 1000u);
  EXPECT_EQ(names[0], "tench");
  EXPECT_EQ(names[134], "crane 134");
  EXPECT_EQ(names[517], "crane 517");
  EXPECT_EQ(names[638], "maillot 638");
  EXPECT_EQ(names[639], "maillot 639");
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), 1000u);
}

Names Parse(const std::string& text) {
  std::istringstream in(text);
  return ParseNetworkClasses(in, "classes.txt");
}

/// The line an InputError from parsing `text` names (0: none; -1: no error).
int ErrorLine(const std::string& text) {
  try {
    Parse(text);
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "classes.txt");
    return e.line();
  }
  return -1;
}

TEST(NetworkClassNames, ParseTrimsLinesAndIgnoresTrailingBlankLines) {
  EXPECT_EQ(Parse("a\nb\n"), (Names{"a", "b"}));
  EXPECT_EQ(Parse("a\r\n  b c \r\n"), (Names{"a", "b c"}));
  EXPECT_EQ(Parse("a\nb"), (Names{"a", "b"}));
  EXPECT_EQ(Parse("a\nb\n\n \n\t\n"), (Names{"a", "b"}));
}

TEST(NetworkClassNames, ABlankLineBeforeAClassIsAnErrorAtThatLine) {
  EXPECT_EQ(ErrorLine("a\n\nb\n"), 2);
  EXPECT_EQ(ErrorLine("\na\n"), 1);
  EXPECT_EQ(ErrorLine("a\nb\n  \n\nc\n"), 3);
  EXPECT_EQ(ErrorLine(""), 0);
  EXPECT_EQ(ErrorLine("\n\n"), 0);
}

TEST(NetworkClassNames, ReadNetworkClassesNamesTheFileItRejects) {
  test::TempDir dir("network_classes");
  const std::string good = dir / "good.txt", gap = dir / "gap.txt", empty = dir / "empty.txt";
  test::WriteText(good, "cat\ndog\n\n");
  test::WriteText(gap, "cat\n\ndog\n");
  test::WriteText(empty, "");
  EXPECT_EQ(ReadNetworkClasses(good), (Names{"cat", "dog"}));
  for (const std::string& bad : {gap, empty, dir / "missing.txt", dir.path().string()}) {
    try {
      ReadNetworkClasses(bad);
      ADD_FAILURE() << bad << " was read";
    } catch (const InputError& e) {
      EXPECT_EQ(e.path(), bad);
      EXPECT_EQ(std::string(e.what()).rfind(bad + ":", 0), 0u) << e.what();
      if (bad == gap) EXPECT_EQ(e.line(), 2) << e.what();
    }
  }
}

// A file of a million and one lines is no class list: the read stops there.
TEST(NetworkClassNames, AListOfMoreThanAMillionClassesIsRejectedAtItsLine) {
  test::TempDir dir("network_classes_huge");
  const std::string huge = dir / "huge.txt";
  std::string text;
  text.reserve(2200000);
  for (int i = 0; i <= 1000000; ++i) text += "c\n";
  test::WriteText(huge, text);
  try {
    ReadNetworkClasses(huge);
    FAIL() << "a list of 1000001 classes was read";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 1000001) << e.what();
  }
}

TEST(NetworkClassNames, BundledListsReadByName) {
  const Names imagenet = ReadNetworkClasses("imagenet-1k");
  ASSERT_EQ(imagenet.size(), 1000u);
  EXPECT_EQ(imagenet.front(), "tench, Tinca tinca");
  EXPECT_EQ(imagenet.back(), "toilet tissue, toilet paper, bathroom tissue");
  const Names coco = ReadNetworkClasses("coco-80");
  ASSERT_EQ(coco.size(), 80u);
  EXPECT_EQ(coco.front(), "person");
  EXPECT_EQ(coco.back(), "toothbrush");
  const Names voc = ReadNetworkClasses("voc-20");
  ASSERT_EQ(voc.size(), 20u);
  EXPECT_EQ(voc.front(), "aeroplane");
  EXPECT_EQ(voc.back(), "tvmonitor");
  EXPECT_THROW(ReadNetworkClasses("imagenet-21k"), InputError);
}

// The bundled lists are the published ones: imagenet-1k line for line the
// class list SqueezeNet's outputs are recorded with, coco-80 the 80 classes of
// Darknet's coco.names in the same order (only six are spelt differently).
TEST(NetworkClassNames, BundledListsMatchTheSharedModelsLists) {
  const std::string models = test::SharedModelsDir();
  if (models.empty()) GTEST_SKIP() << "../shared/models not available";
  EXPECT_EQ(ReadNetworkClasses("imagenet-1k"),
            ReadNetworkClasses(models + "/squeezenet1.0/classification_classes_ILSVRC2012.txt"));
  const Names coco = ReadNetworkClasses("coco-80"),
              darknet = ReadNetworkClasses(models + "/yolo-fastest-1.1/coco.names");
  ASSERT_EQ(coco.size(), darknet.size());
  int different = 0;
  for (size_t i = 0; i < coco.size(); ++i) different += coco[i] != darknet[i];
  EXPECT_EQ(different, 6);
  EXPECT_EQ(darknet[60], "diningtable");
  EXPECT_EQ(coco[60], "dining table");
}

}  // namespace
}  // namespace semap
