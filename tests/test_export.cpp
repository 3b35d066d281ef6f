#include <gtest/gtest.h>

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <filesystem>
#include <limits>

#include "semap/io/atomic_file.hpp"
#include "semap/base/error.hpp"
#include "semap/io/cloud_file.hpp"
#include "test_util.hpp"

namespace semap {
namespace {

pcl::PointCloud<pcl::PointXYZRGBL> Sample() {
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  for (int i = 0; i < 5; ++i) {
    pcl::PointXYZRGBL p;
    p.x = 0.1f * i, p.y = -0.2f * i, p.z = 1.5f + i;
    p.r = static_cast<uint8_t>(10 * i), p.g = 200, p.b = static_cast<uint8_t>(255 - i);
    p.label = static_cast<uint32_t>(i * 3);
    cloud.push_back(p);
  }
  return cloud;
}

template <typename PointT>
void ExpectSame(const pcl::PointCloud<pcl::PointXYZRGBL>& a, const pcl::PointCloud<PointT>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_FLOAT_EQ(a[i].x, b[i].x);
    EXPECT_FLOAT_EQ(a[i].z, b[i].z);
    EXPECT_EQ(a[i].r, b[i].r);
    EXPECT_EQ(a[i].b, b[i].b);
    EXPECT_EQ(a[i].label, b[i].label);
  }
}

TEST(Export, PclReadsOurFiles) {
  // PCL's own readers are the oracle for the files viewers will open.
  test::TempDir dir("export_pcl");
  const auto cloud = Sample();
  SavePcd(dir / "c.pcd", cloud);
  SavePly(dir / "c.ply", cloud);
  pcl::PointCloud<pcl::PointXYZRGBL> back;
  ASSERT_EQ(pcl::io::loadPCDFile(dir / "c.pcd", back), 0);
  ExpectSame(cloud, back);
  ASSERT_EQ(pcl::io::loadPLYFile(dir / "c.ply", back), 0);
  ExpectSame(cloud, back);
  // And ours reads what PCL writes (ascii and binary).
  pcl::io::savePCDFileASCII(dir / "pcl_ascii.pcd", cloud);
  pcl::io::savePCDFileBinary(dir / "pcl_bin.pcd", cloud);
  pcl::PointCloud<pcl::PointXYZRGBL> ours;
  LoadCloud(dir / "pcl_ascii.pcd", ours);
  ExpectSame(cloud, ours);
  LoadCloud(dir / "pcl_bin.pcd", ours);
  ExpectSame(cloud, ours);
}

TEST(Export, PcdAndPlyRoundTrip) {
  test::TempDir dir("export");
  const auto cloud = Sample();
  SavePcd(dir / "c.pcd", cloud);
  SavePly(dir / "c.ply", cloud);
  pcl::PointCloud<pcl::PointXYZRGBL> back;
  LoadCloud(dir / "c.pcd", back);
  ExpectSame(cloud, back);
  LoadCloud(dir / "c.ply", back);
  ExpectSame(cloud, back);
  EXPECT_NE(test::ReadText(dir / "c.pcd").find("DATA binary"), std::string::npos);
  EXPECT_NE(test::ReadText(dir / "c.ply").find("binary_little_endian"), std::string::npos);
  // Coordinates only, into a labelled type: label reads back as written.
  pcl::PointCloud<pcl::PointXYZL> xyzl;
  LoadCloud(dir / "c.pcd", xyzl);
  EXPECT_EQ(xyzl[4].label, 12u);
}

TEST(Export, ACountedCloudKeepsItsCountsAsTheFieldCount) {
  // cloud.pcd: x y z rgb and the depth samples per voxel as "count", which
  // PCL reads like any uint field and semap reads back; a cloud without the
  // field (an older cloud.pcd) reads with no counts.
  test::TempDir dir("export");
  const auto cloud = Sample();
  SaveCountedPcd(dir / "c.pcd", cloud.size(), [&](size_t first, size_t count, pcl::PointXYZRGBL* p) {
    std::copy(cloud.begin() + first, cloud.begin() + first + count, p);
  });
  EXPECT_NE(test::ReadText(dir / "c.pcd").find("FIELDS x y z rgb count\n"), std::string::npos);
  pcl::PointCloud<pcl::PointXYZRGBL> back;
  ASSERT_TRUE(LoadCountedCloud(dir / "c.pcd", back));
  ExpectSame(cloud, back);
  pcl::PCLPointCloud2 blob;
  ASSERT_EQ(pcl::io::loadPCDFile(dir / "c.pcd", blob), 0);
  ASSERT_EQ(blob.fields.size(), 5u);
  EXPECT_EQ(blob.fields[4].name, "count");
  EXPECT_EQ(blob.fields[4].datatype, pcl::PCLPointField::UINT32);
  // Read as a labeled cloud, it has no "label".
  LoadCloud(dir / "c.pcd", back);
  EXPECT_EQ(back[4].label, 0u);
  SavePcd(dir / "plain.pcd", cloud);
  EXPECT_FALSE(LoadCountedCloud(dir / "plain.pcd", back));
  EXPECT_EQ(back.size(), cloud.size());
  EXPECT_EQ(back[4].label, 0u);
}

/// A cloud of more than two write blocks: written from the cloud and from a
/// block fill, the files are the same bytes, the fill sees consecutive
/// ranges of at most 32768 points, and PCL reads every point back.
TEST(Export, BlockFilledFilesEqualCloudFilesAcrossBlocks) {
  test::TempDir dir("export_blocks");
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  for (int i = 0; i < 70001; ++i) {
    pcl::PointXYZRGBL p;
    p.x = 0.001f * i, p.y = -0.5f * (i % 7), p.z = 1.0f + 1e-4f * i;
    p.r = static_cast<uint8_t>(i), p.g = static_cast<uint8_t>(i >> 8), p.b = 7;
    p.a = 255;
    p.label = static_cast<uint32_t>(i % 13);
    cloud.push_back(p);
  }
  SavePcd(dir / "cloud.pcd", cloud);
  SavePly(dir / "cloud.ply", cloud);
  std::vector<std::pair<size_t, size_t>> ranges;
  const PointBlockFill<pcl::PointXYZRGBL> fill = [&](size_t first, size_t count, pcl::PointXYZRGBL* points) {
    ranges.emplace_back(first, count);
    for (size_t i = 0; i < count; ++i) points[i] = cloud[first + i];
  };
  SavePcd(dir / "fill.pcd", cloud.size(), fill);
  ASSERT_EQ(ranges.size(), 3u);
  for (size_t k = 0; k < ranges.size(); ++k) {
    EXPECT_EQ(ranges[k].first, k == 0 ? 0 : ranges[k - 1].first + ranges[k - 1].second);
    EXPECT_LE(ranges[k].second, 32768u);
  }
  EXPECT_EQ(ranges.back().first + ranges.back().second, cloud.size());
  SavePly(dir / "fill.ply", cloud.size(), fill);
  EXPECT_EQ(test::ReadText(dir / "fill.pcd"), test::ReadText(dir / "cloud.pcd"));
  EXPECT_EQ(test::ReadText(dir / "fill.ply"), test::ReadText(dir / "cloud.ply"));
  pcl::PointCloud<pcl::PointXYZRGBL> back;
  ASSERT_EQ(pcl::io::loadPCDFile(dir / "fill.pcd", back), 0);
  ExpectSame(cloud, back);
  ASSERT_EQ(pcl::io::loadPLYFile(dir / "fill.ply", back), 0);
  ExpectSame(cloud, back);
}

TEST(Export, EmptyCloudsAreValidFiles) {
  test::TempDir dir("export_empty");
  SavePcd(dir / "e.pcd", pcl::PointCloud<pcl::PointXYZRGB>());
  SavePly(dir / "e.ply", pcl::PointCloud<pcl::PointXYZRGB>());
  pcl::PointCloud<pcl::PointXYZRGB> back;
  back.resize(3);
  LoadCloud(dir / "e.pcd", back);
  EXPECT_TRUE(back.empty());
  LoadCloud(dir / "e.ply", back);
  EXPECT_TRUE(back.empty());
}

TEST(Export, LoadErrorsNameTheFile) {
  test::TempDir dir("export_bad");
  test::WriteText(dir / "bad.pcd", "garbage\n");
  test::WriteText(dir / "short.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                                     "WIDTH 5\nHEIGHT 1\nPOINTS 5\nDATA binary\n0123456789");
  pcl::PointCloud<pcl::PointXYZ> xyz;
  EXPECT_THROW(LoadCloud(dir / "short.pcd", xyz), InputError);
  pcl::PointCloud<pcl::PointXYZL> cloud;
  try {
    LoadCloud(dir / "bad.pcd", cloud);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), dir / "bad.pcd");
  }
  EXPECT_THROW(LoadCloud(dir / "missing.pcd", cloud), InputError);
  EXPECT_THROW(LoadCloud(dir / "x.obj", cloud), InputError);
}

TEST(Export, ANonFinitePointIsAnErrorOrLeftOutOnRequest) {
  test::TempDir dir("export_nan");
  // Binary: an ascii "nan" is no number to the reader already.
  const float xyz[9] = {1, 2, 3, std::numeric_limits<float>::quiet_NaN(), 0, 0,
                        4, 5, std::numeric_limits<float>::infinity()};
  std::string bytes = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
                      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA binary\n";
  bytes.append(reinterpret_cast<const char*>(xyz), sizeof(xyz));
  test::WriteText(dir / "nan.pcd", bytes);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  try {
    LoadCloud(dir / "nan.pcd", cloud);
    FAIL() << "a NaN point was read";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), dir / "nan.pcd");
    EXPECT_NE(std::string(e.what()).find("point 1 of 3"), std::string::npos) << e.what();
  }
  LoadCloud(dir / "nan.pcd", cloud, NonFinitePoints::kSkip);
  ASSERT_EQ(cloud.size(), 1u);
  EXPECT_EQ(cloud[0].z, 3.0f);
}

TEST(AtomicFile, FailedWriteLeavesNoFile) {
  test::TempDir dir("atomic");
  EXPECT_THROW(WriteFileAtomic(dir / "f.txt",
                               [](std::ostream& out) {
                                 out << "half";
                                 throw Error("interrupted");
                               }),
               Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "f.txt"));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 0);
  WriteTextAtomic(dir / "f.txt", "whole");
  EXPECT_EQ(test::ReadText(dir / "f.txt"), "whole");
}

}  // namespace
}  // namespace semap
