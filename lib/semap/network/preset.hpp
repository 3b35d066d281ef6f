// Model presets: a small "key = value" file per known network with its
// preprocessing and output kind (data/presets/NAME.ini, compiled in). The
// keys are the flags of semap classify / detect without the dashes; a preset
// fills those settings, and flags given explicitly override it.
#pragma once

#include <string>
#include <vector>

#include "semap/base/settings.hpp"

namespace semap {

struct Preset {
  struct Line {
    std::string key, value;
    int line = 0;  ///< 1-based line in the preset
  };
  std::string name;    ///< as given (--preset NAME)
  std::string source;  ///< "preset NAME" (bundled) or the file path, for messages
  std::string kind;    ///< "classifier" or "detector"
  std::vector<Line> lines;  ///< every setting but kind, in file order
};

/// A bundled preset by name, or else a preset file at `name_or_path` (a
/// path holding '/' or ending in ".ini").
/// Throws UsageError(flag) for an unknown name (listing the bundled ones),
/// InputError(file, line) for a line that is not "key = value" or a
/// preset without "kind = classifier|detector".
Preset LoadPreset(const std::string& name_or_path, const std::string& flag = "--preset");

/// Sets the rows of `table` (flags without prefix) named by the preset.
/// Throws InputError(source, line) for a key that is not in `table` or a
/// value that does not parse, and UsageError(flag) when the preset's kind is
/// not `kind` ("a detector preset given to classify").
void ApplyPreset(const Preset& preset, const SettingTable& table, const std::string& kind,
                 const std::string& flag = "--preset");

}  // namespace semap
