// Files of the repository's data/ folder compiled into semap, so the
// installed tool needs no data path: model presets (data/presets/*.ini) and
// class lists (data/labels/*.txt), each by its file name without extension.
#pragma once

#include <string>
#include <vector>

namespace semap {

enum class BundledKind { kPreset, kClassList };

/// The text of bundled file `name` of `kind`, or nullptr.
const std::string* FindBundled(BundledKind kind, const std::string& name);

/// The names of every bundled file of `kind`, sorted.
std::vector<std::string> BundledNames(BundledKind kind);

}  // namespace semap
