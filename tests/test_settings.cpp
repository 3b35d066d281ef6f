// The setting tables (base/settings.hpp and the tables of each subsystem):
// bounds and their messages, exact text of reals, and through the real
// binary: every setting of `semap map` survives summary.json and the
// --config round trip, and a bad value of any setting is a usage error
// naming its flag.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "semap/base/error.hpp"
#include "semap/base/settings.hpp"
#include "semap/grid/grid_settings.hpp"
#include "semap/mapping/mapping_settings.hpp"
#include "semap/mapping/pipeline.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

TEST(Settings, BoundsReadAsWritten) {
  const Bounds half_open = ParseBounds("[0, 0.5)");
  EXPECT_TRUE(half_open.Contains(0.0));
  EXPECT_TRUE(half_open.Contains(0.49));
  EXPECT_FALSE(half_open.Contains(0.5));
  EXPECT_FALSE(half_open.Contains(-0.01));
  const Bounds positive = ParseBounds("> 0");
  EXPECT_FALSE(positive.Contains(0.0));
  EXPECT_TRUE(positive.Contains(1e-9));
  EXPECT_FALSE(positive.Contains(INFINITY));  // every real must be finite
  EXPECT_FALSE(positive.Contains(NAN));
  EXPECT_TRUE(ParseBounds(">= 1").Contains(1.0));
  EXPECT_FALSE(ParseBounds("(0, 180]").Contains(0.0));
  EXPECT_TRUE(ParseBounds("(0, 180]").Contains(180.0));
  EXPECT_TRUE(ParseBounds("").Contains(-1e300));
  EXPECT_FALSE(ParseBounds("").Contains(INFINITY));
  EXPECT_THROW(ParseBounds("0..1"), std::invalid_argument);
  EXPECT_THROW(ParseBounds("[0, 1"), std::invalid_argument);
}

TEST(Settings, CheckNamesTheFlagAndTheBounds) {
  double radius_m = 0.0;
  int beams = 65;
  try {
    CheckSettings({Real("radius", &radius_m, "m", "", "> 0")});
    FAIL() << "expected UsageError";
  } catch (const UsageError& e) {
    EXPECT_EQ(e.field(), "--radius");
    EXPECT_STREQ(e.what(), "--radius: must be > 0 m");
  }
  try {
    CheckSettings({Integer("beams", &beams, "", "", "[1, 64]")});
    FAIL() << "expected UsageError";
  } catch (const UsageError& e) {
    EXPECT_STREQ(e.what(), "--beams: must be in [1, 64]");
  }
  beams = 64;
  radius_m = 0.1;
  EXPECT_NO_THROW(CheckSettings({Real("radius", &radius_m, "m", "", "> 0"), Integer("beams", &beams, "", "", "[1, 64]")}));
}

TEST(Settings, RealsAreWrittenShortAndReadBackExactly) {
  EXPECT_EQ(FormatReal(0.4), "0.4");
  EXPECT_EQ(FormatReal(0.002), "0.002");
  EXPECT_EQ(FormatReal(30), "30");
  for (double x : {0.1 + 0.2, 1.0 / 3.0, 2e-3, 123456.789, 1e-12}) {
    EXPECT_EQ(std::stod(FormatReal(x)), x) << FormatReal(x);
  }
}

TEST(Settings, IniHasOneLinePerValueAndListItem) {
  double th1 = 0.5;
  bool score_weight = false;
  std::vector<std::string> keep = {"a", "web site"};
  std::string init_poses;
  const std::string ini = SettingsIni({Real("th1", &th1, "", ""), Switch("score-weight", &score_weight, ""),
                                       List("keep", &keep, ""), Text("init-poses", &init_poses, "FILE", "")});
  EXPECT_EQ(ini, "th1 = 0.5\nscore-weight = false\nkeep = a\nkeep = web site\n");  // empty text: no line
}

// Every table row is a distinct flag with help.
TEST(Settings, MapAndGridTablesHaveUniqueDocumentedFlags) {
  MapConfig config;
  PoseConfig poses;
  GridConfig grid;
  InfluenceConfig influence;
  SettingTable grid_table = Settings(grid);
  Append(grid_table, Settings(influence));
  for (const SettingTable& table : {MapSettings(config, poses), grid_table}) {
    std::set<std::string> flags;
    for (const Setting& s : table) {
      EXPECT_TRUE(flags.insert(s.flag).second) << s.flag << " twice";
      EXPECT_FALSE(s.help.empty()) << s.flag;
    }
  }
}

// One non-default, valid value of every setting of `semap map` (as text).
// The test fails when a row is added without one here.
std::map<std::string, std::string> NonDefaultMapValues(const std::string& seq) {
  return {{"method", "posts"},
          {"voxel", "0.0312345678901234"},
          {"noise-merge", "2.5"},
          {"max-dt", "0.025"},
          {"threads", "1"},
          {"no-plots", "true"},
          {"formats", "ply"},
          {"stride", "2"},
          {"min-depth", "0.2"},
          {"max-depth", "7.5"},
          {"top-n", "2"},
          {"keep", "a,b"},
          {"drop", "c"},
          {"keep-file", seq + "/keep.txt"},
          {"drop-file", seq + "/drop.txt"},
          {"th1", "0.5"},
          {"th2", "0.3"},
          {"crop", "obb"},
          {"crop-when", "always"},
          {"beams", "3"},
          {"box-shrink", "0.2"},
          {"box-depth-gate", "0.4"},
          {"max-range", "6"},
          {"post-merge", "0.05"},
          {"post-decay", "0.5"},
          {"post-remove-below", "0.1"},
          {"min-voxel-samples", "5"},
          {"radius", "0.2"},
          {"influence", "gaussian"},
          {"epsilon", "100"},
          {"score-weight", "true"},
          {"min-influence", "0.2"},
          {"post-index", "kdtree"},
          {"poses", "groundtruth"},
          {"init-poses", seq + "/groundtruth.txt"},
          {"initial-pose", "groundtruth"},
          {"on-icp-failure", "integrate"},
          {"icp", "gicp"},
          {"icp-voxel", "0.03"},
          {"icp-iterations", "7"},
          {"icp-downsample", "1"},
          {"max-correspondence", "0.2"},
          {"icp-max-depth", "5"},
          {"min-inlier-ratio", "0.4"},
          {"max-rmse", "0.03"},
          {"filter-depth", "false"},
          {"depth-filter-radius", "3"},
          {"depth-filter-sigma-space", "2"},
          {"depth-filter-sigma-depth", "0.02"},
          {"icp-min-depth", "0.2"},
          {"pyramid-levels", "4"},
          {"huber", "0.004"},
          {"noise-exponent", "1.5"},
          {"photometric-scale", "0.2"},
          {"photometric", "off"},
          {"features", "false"},
          {"degeneracy-aware", "false"},
          {"feature-count", "300"},
          {"feature-min-inliers", "15"},
          {"feature-inlier", "0.02"},
          {"doubtful-prior", "0.05"},
          {"doubtful-prior-deg", "3"},
          {"keyframe-distance", "0.2"},
          {"keyframe-angle", "10"},
          {"loop-closure", "false"},
          {"loop-radius", "1.5"},
          {"loop-angle", "45"},
          {"loop-gap", "4"},
          {"loop-min-inliers", "30"},
          {"loop-max-correction", "0.5"},
          {"max-normal-angle", "40"},
          {"pcl-iterations", "20"},
          {"model-window", "20"},
          {"min-valid-pixels", "100"},
          {"min-conditioning", "0.001"},
          {"max-prior-deviation", "0.4"},
          {"max-prior-deviation-deg", "20"},
          {"reseed-after-failures", "3"}};
}

/// A summary.json config value as the text a flag takes.
std::string TextOf(const nlohmann::json& v) {
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) return FormatReal(v.get<double>());
  if (v.is_array()) {
    std::string joined;
    for (const auto& item : v) joined += (joined.empty() ? "" : ",") + item.get<std::string>();
    return joined;
  }
  return v.get<std::string>();
}

/// A tiny sequence with one detector box per frame (for --method posts).
void WriteTinyPostsSequence(const std::string& seq) {
  test::WriteTinySequence(seq, 6);
  std::ostringstream rows;
  rows << "timestamp,label,score,x_min,y_min,x_max,y_max\n";
  for (int i = 0; i < 6; ++i) rows << std::to_string(100.0 + i / 30.0) << ",door,0.9,4,4,28,20\n";
  test::WriteText(seq + "/detections.csv", rows.str());
}

// Every setting set to a non-default value on the command line: summary.json
// holds each (registration included), config.ini holds each, and a run from
// that config.ini reads every one back equal.
TEST(Settings, EverySettingSurvivesSummaryAndConfigRoundTrip) {
  test::TempDir dir("settings_round_trip");
  const std::string seq = dir / "seq", out = dir / "a", again = dir / "b";
  WriteTinyPostsSequence(seq);
  test::WriteText(seq + "/keep.txt", "a\n");
  test::WriteText(seq + "/drop.txt", "c\n");
  MapConfig config;
  PoseConfig poses;
  const SettingTable table = MapSettings(config, poses);
  std::map<std::string, std::string> values = NonDefaultMapValues(seq);
  std::string args;
  for (const Setting& s : table) {
    ASSERT_EQ(values.count(s.flag), 1u) << "no test value for --" << s.flag;
    const std::string& value = values[s.flag];
    EXPECT_NE(value, ValueText(s)) << "--" << s.flag << ": the test value is the default";
    if (s.is_switch) {
      if (value == "true") args += " --" + s.flag;
    } else {
      args += " --" + s.flag + " '" + value + "'";
    }
  }
  EXPECT_EQ(values.size(), table.size()) << "test values for flags that are not settings";

  std::string err;
  ASSERT_EQ(test::RunSemap("map " + seq + " --out " + out + " -q" + args, nullptr, &err), 0) << err;
  const auto summary = nlohmann::json::parse(test::ReadText(out + "/summary.json"));
  const nlohmann::json& block = summary["config"];
  ASSERT_EQ(block.size(), table.size() + 1) << block.dump(1);  // + config_ini
  for (const Setting& s : table) {
    ASSERT_TRUE(block.contains(s.flag)) << s.flag;
    EXPECT_EQ(TextOf(block[s.flag]), values[s.flag]) << s.flag;
  }
  EXPECT_EQ(block["config_ini"], test::ReadText(out + "/config.ini"));
  const std::string ini = test::ReadText(out + "/config.ini");
  for (const Setting& s : table) EXPECT_NE(ini.find("\n" + s.flag + " = "), std::string::npos) << s.flag;

  ASSERT_EQ(test::RunSemap("map --config " + out + "/config.ini --out " + again + " -q", nullptr, &err), 0) << err;
  nlohmann::json read_back = nlohmann::json::parse(test::ReadText(again + "/summary.json"))["config"];
  nlohmann::json written = block;
  read_back.erase("config_ini");
  written.erase("config_ini");
  EXPECT_EQ(read_back, written);
}

// The defaults: summary.json names every setting, the registration ones too.
TEST(Settings, SummaryConfigHoldsEveryTableEntry) {
  test::TempDir dir("settings_summary");
  const std::string seq = dir / "seq", out = dir / "out";
  test::WriteTinySequence(seq, 4);
  std::string err;
  ASSERT_EQ(test::RunSemap("map " + seq + " --out " + out + " --poses groundtruth -q", nullptr, &err), 0) << err;
  const auto block = nlohmann::json::parse(test::ReadText(out + "/summary.json"))["config"];
  MapConfig config;
  PoseConfig poses;
  const nlohmann::json expected = MapSettingsJson(config, poses);
  for (const auto& [flag, value] : expected.items()) {
    if (flag == "poses") continue;  // given on the command line
    EXPECT_EQ(block[flag], value) << flag;
  }
  EXPECT_EQ(block["poses"], "groundtruth");
  for (const char* flag : {"icp", "icp-voxel", "max-rmse", "depth-filter-sigma-depth", "reseed-after-failures"}) {
    EXPECT_TRUE(block.contains(flag)) << flag;
  }
}

/// A value outside a row's bounds, or a name no choice accepts.
std::string BadValue(const Setting& s) {
  if (std::holds_alternative<ChoiceField>(s.field)) return "bogus";
  const Bounds& b = s.bounds;
  double v = std::isfinite(b.lo) ? (b.lo_open ? b.lo : b.lo - 1) : (std::isfinite(b.hi) ? b.hi + 1 : INFINITY);
  if (std::holds_alternative<int*>(s.field)) return std::to_string(static_cast<int>(v));
  return std::isfinite(v) ? FormatReal(v) : "inf";
}

// A bad value of any number or choice of `semap map`: exit 2, one message
// naming the flag, no output directory.
TEST(Settings, MapValidationFromTheTableNamesTheFlag) {
  test::TempDir dir("settings_validation");
  const std::string seq = dir / "seq";
  test::WriteTinySequence(seq, 3);
  MapConfig config;
  PoseConfig poses;
  int checked = 0;
  for (const Setting& s : MapSettings(config, poses)) {
    const bool number = std::holds_alternative<double*>(s.field) || std::holds_alternative<int*>(s.field);
    if (!number && !std::holds_alternative<ChoiceField>(s.field)) continue;
    std::string err;
    const std::string args = " --" + s.flag + " " + BadValue(s);
    EXPECT_EQ(test::RunSemap("map " + seq + " --out " + (dir / "o") + args, nullptr, &err), 2) << args;
    EXPECT_EQ(err.find("semap: --" + s.flag + ": "), 0u) << args << ": " << err;
    EXPECT_FALSE(std::filesystem::exists(dir / "o")) << args;
    ++checked;
  }
  EXPECT_GT(checked, 40);
}

// The same in-process for the grid's tables, whose --radius default differs.
TEST(Settings, GridValidationFromTheTableNamesTheFlag) {
  GridConfig grid;
  InfluenceConfig influence;
  SettingTable table = Settings(grid);
  Append(table, Settings(influence));
  for (const Setting& s : table) {
    GridConfig g;
    InfluenceConfig i;
    SettingTable fresh = Settings(g);
    Append(fresh, Settings(i));
    const Setting& row = *FindSetting(fresh, s.flag);
    if (auto* real = std::get_if<double*>(&row.field)) {
      **real = NAN;
    } else {
      continue;
    }
    try {
      Validate(g);
      Validate(i);
      ADD_FAILURE() << s.flag << ": NaN accepted";
    } catch (const UsageError& e) {
      EXPECT_EQ(e.field(), "--" + s.flag);
    }
  }
}

}  // namespace
}  // namespace semap
