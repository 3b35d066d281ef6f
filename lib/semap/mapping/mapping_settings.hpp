// The setting tables of mapping (base/settings.hpp): hysteresis, influence,
// posts, the map run (MapConfig, with the tables of its parts) and the pose
// source (PoseConfig, with registration's). SettingsJson gives summary.json's
// "config" object: every setting, keyed by its flag.
#pragma once

#include <nlohmann/json_fwd.hpp>

#include "semap/base/settings.hpp"
#include "semap/mapping/hysteresis.hpp"
#include "semap/mapping/influence_formula.hpp"
#include "semap/mapping/post_map.hpp"

namespace semap {

struct MapConfig;   // pipeline.hpp
struct PoseConfig;

SettingTable Settings(HysteresisConfig& config);
/// threads is not a setting here: the run sets it from MapConfig::threads (--threads).
SettingTable Settings(InfluenceConfig& config);
/// Includes the influence rows; the depth range and tolerance of the decay
/// are not settings.
SettingTable Settings(PostsConfig& config);
/// Every setting of MapConfig, those of cloud, preselect, hysteresis and posts included.
SettingTable Settings(MapConfig& config);
/// The pose source and every registration setting.
SettingTable Settings(PoseConfig& config);

/// Every setting of a map run: Settings(config) then Settings(poses).
SettingTable MapSettings(MapConfig& config, PoseConfig& poses);

/// summary.json's "config": SettingsJson(MapSettings(config, poses)) of copies.
nlohmann::json MapSettingsJson(MapConfig config, PoseConfig poses);

/// The table's values as one JSON object keyed by flag: numbers, true/false,
/// strings, and lists as arrays.
nlohmann::json SettingsJson(const SettingTable& table);

}  // namespace semap
