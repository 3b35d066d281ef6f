#include "semap/network/bundled.hpp"

#include <algorithm>
#include <map>

namespace semap {

// Defined in the generated bundled_data.cpp (lib/CMakeLists.txt).
struct BundledFile {
  const char* kind;  // "presets" or "labels"
  const char* name;
  const char* text;
};
extern const BundledFile kBundledFiles[];
extern const int kBundledFileCount;

namespace {

const std::map<std::pair<int, std::string>, std::string>& Files() {
  static const auto* files = [] {
    auto* map = new std::map<std::pair<int, std::string>, std::string>;
    for (int i = 0; i < kBundledFileCount; ++i) {
      const BundledFile& f = kBundledFiles[i];
      const int kind = std::string(f.kind) == "presets" ? 0 : 1;
      (*map)[{kind, f.name}] = f.text;
    }
    return map;
  }();
  return *files;
}

int KindIndex(BundledKind kind) { return kind == BundledKind::kPreset ? 0 : 1; }

}  // namespace

const std::string* FindBundled(BundledKind kind, const std::string& name) {
  const auto it = Files().find({KindIndex(kind), name});
  return it == Files().end() ? nullptr : &it->second;
}

std::vector<std::string> BundledNames(BundledKind kind) {
  std::vector<std::string> names;
  for (const auto& [key, text] : Files()) {
    if (key.first == KindIndex(kind)) names.push_back(key.second);
  }
  return names;
}

}  // namespace semap
