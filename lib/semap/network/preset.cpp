#include "semap/network/preset.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"
#include "semap/network/bundled.hpp"

namespace semap {

namespace {

constexpr uintmax_t kMaxPresetBytes = 64 * 1024;  // a preset is a dozen lines

Preset ParsePreset(std::istream& in, Preset preset) {
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const std::string text = Trim(line);
    if (text.empty() || text[0] == '#') continue;
    const auto equals = text.find('=');
    if (equals == std::string::npos || Trim(text.substr(0, equals)).empty()) {
      throw InputError(preset.source, n, "not 'key = value': '" + Excerpt(text) + "'");
    }
    const std::string key = Trim(text.substr(0, equals)), value = Trim(text.substr(equals + 1));
    if (key == "kind") {
      if (value != "classifier" && value != "detector") {
        throw InputError(preset.source, n, "kind must be classifier or detector, not '" + Excerpt(value) + "'");
      }
      preset.kind = value;
    } else {
      preset.lines.push_back({key, value, n});
    }
  }
  if (preset.kind.empty()) throw InputError(preset.source, "has no 'kind = classifier' or 'kind = detector' line");
  return preset;
}

}  // namespace

Preset LoadPreset(const std::string& name_or_path, const std::string& flag) {
  Preset preset;
  preset.name = name_or_path;
  if (const std::string* text = FindBundled(BundledKind::kPreset, name_or_path)) {
    preset.source = "preset " + name_or_path;
    std::istringstream in(*text);
    return ParsePreset(in, preset);
  }
  const bool looks_like_path = name_or_path.find('/') != std::string::npos ||
                               (name_or_path.size() > 4 && name_or_path.substr(name_or_path.size() - 4) == ".ini");
  if (!looks_like_path) {
    std::string known;
    for (const std::string& name : BundledNames(BundledKind::kPreset)) known += (known.empty() ? "" : ", ") + name;
    throw UsageError(flag, "unknown preset '" + name_or_path + "' (known: " + known + "; or a preset file)");
  }
  preset.source = name_or_path;
  std::ifstream in = OpenText(name_or_path, "preset file");
  std::error_code ec;
  if (std::filesystem::file_size(name_or_path, ec) > kMaxPresetBytes) {
    throw InputError(name_or_path, "over " + std::to_string(kMaxPresetBytes / 1024) + " KB: not a preset file");
  }
  return ParsePreset(in, preset);
}

void ApplyPreset(const Preset& preset, const SettingTable& table, const std::string& kind, const std::string& flag) {
  if (preset.kind != kind) {
    throw UsageError(flag, preset.source + " is a " + preset.kind + " preset, not a " + kind + " one");
  }
  for (const Preset::Line& line : preset.lines) {
    const Setting* setting = FindSetting(table, line.key);
    if (!setting) throw InputError(preset.source, line.line, "unknown key '" + Excerpt(line.key) + "'");
    try {
      SetFromText(*setting, line.value);
      CheckSettings({*setting});
    } catch (const UsageError& e) {
      throw InputError(preset.source, line.line, line.key + ": " + e.what());
    }
  }
}

}  // namespace semap
