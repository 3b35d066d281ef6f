// posts.csv and posts.pcd, the files of a post map (written by `semap map
// --method posts`, read back by `semap grid`). Label names in posts.csv are
// CSV fields (quoted when they hold a comma or a quote, see csv.hpp).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "semap/mapping/post_map.hpp"

namespace semap {

/// posts.csv: header "x,y,z,label,score_max,score_mean,count,strength,timestamp[,label2,score2,...]".
void WritePostsCsv(const std::string& path, const PostMap& posts);
/// posts.pcd (ASCII, PCL-readable): FIELDS x y z label score count; label =
/// index into posts.labels(), score = mean score.
void WritePostsPcd(const std::string& path, const PostMap& posts);

/// One row of posts.csv as read back.
struct PostRecord {
  Eigen::Vector3f position_W = Eigen::Vector3f::Zero();
  std::string label;
  float score_max = 0, score_mean = 0, strength = 1;
  int count = 1;
  double timestamp = 0;
};
/// Throws InputError with file and line on malformed rows.
std::vector<PostRecord> ReadPostsCsv(const std::string& path);

}  // namespace semap
