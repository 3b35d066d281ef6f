#include "semap/network/class_names.hpp"

#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"
#include "semap/network/bundled.hpp"

namespace semap {

namespace {

constexpr size_t kMaxClasses = 1000000;  // ImageNet-21k has 21 841

}  // namespace

std::vector<std::string> ReadNetworkClasses(const std::string& path) {
  const std::string* bundled = FindBundled(BundledKind::kClassList, path);
  if (bundled && !std::filesystem::exists(path)) {
    std::istringstream in(*bundled);
    return ParseNetworkClasses(in, "class list " + path);
  }
  std::ifstream in = OpenText(path, "classes file");
  return ParseNetworkClasses(in, path);
}

std::vector<std::string> ParseNetworkClasses(std::istream& in, const std::string& path) {
  std::vector<std::string> lines;
  std::string line;
  int blank_line = 0;
  for (int n = 1; std::getline(in, line); ++n) {
    const std::string name = Trim(line);
    if (name.empty()) {
      if (!blank_line) blank_line = n;
      continue;
    }
    if (blank_line) throw InputError(path, blank_line, "blank line in the class list (one class per line)");
    if (lines.size() == kMaxClasses) {
      throw InputError(path, n, "more than " + std::to_string(kMaxClasses) + " classes: not a class list");
    }
    lines.push_back(name);
  }
  if (in.bad()) throw InputError(path, "read failed");
  if (lines.empty()) throw InputError(path, "has no classes (one class per line)");
  return lines;
}

std::vector<std::string> ClassNames(const std::vector<std::string>& classes) {
  std::vector<std::string> names;
  names.reserve(classes.size());
  std::map<std::string, int> count;
  for (size_t i = 0; i < classes.size(); ++i) {
    std::string name = Trim(classes[i].substr(0, classes[i].find(',')));
    if (name.empty()) name = "class " + std::to_string(i);
    ++count[name];
    names.push_back(name);
  }
  for (size_t i = 0; i < names.size(); ++i) {
    if (count[names[i]] > 1) names[i] += " " + std::to_string(i);
  }
  // A name made so may equal another class's own name ("a", "a", "a 1"):
  // later ones take their index again until every name differs.
  std::set<std::string> used;
  for (size_t i = 0; i < names.size(); ++i) {
    while (!used.insert(names[i]).second) names[i] += " " + std::to_string(i);
  }
  return names;
}

}  // namespace semap
