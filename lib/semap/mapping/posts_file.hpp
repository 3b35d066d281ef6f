// posts.csv and posts.pcd, the files of a post map (written by `semap map
// --method posts`, read back by `semap grid` and `semap objects`), and
// beam_ends.csv, its boxes' beam ends (read back by `semap objects`). Label names in posts.csv are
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

/// beam_ends.csv: header "box,frame,label,x,y,z", one row per beam end of
/// posts.footprints(); box counts from 0 in the order the boxes came, frame
/// is the integrated frame's index (its row in poses.txt, from 0).
void WriteBeamEndsCsv(const std::string& path, const PostMap& posts);
/// The footprints of beam_ends.csv, labels as indices of `label_names`.
/// Throws InputError with file and line on malformed rows, a label not in
/// label_names, or boxes out of order.
DetectionFootprints ReadBeamEndsCsv(const std::string& path, const std::vector<std::string>& label_names);

}  // namespace semap
