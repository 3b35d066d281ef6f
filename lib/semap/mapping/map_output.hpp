// The files of a `semap map` result: per-label clouds, the merged labeled
// map, cloud.pcd (the whole registered map), classes.txt, poses.txt and
// summary.json; labels_selected.csv and
// profile.csv (hysteresis), posts.pcd and posts.csv (posts),
// registration.csv (ICP). Every file is written atomically into an OutputDir.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "semap/io/atomic_file.hpp"
#include "semap/mapping/pipeline.hpp"

namespace semap {

/// Writes everything but the configuration file. `config_text` is the
/// configuration as written to config.ini, embedded in summary.json.
void WriteMapOutputs(const OutputDir& out, const MapResult& result, const Mapper& mapper,
                     const MapConfig& config, const PoseConfig& poses, const std::string& config_text);

}  // namespace semap
