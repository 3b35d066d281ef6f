#include "semap/batch/manifest.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <sstream>

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"
#include "semap/batch/shell_words.hpp"

namespace semap {

namespace {

namespace fs = std::filesystem;

std::string Absolute(const std::string& path, const std::string& base_dir) {
  fs::path p(path);
  if (p.is_relative()) p = fs::absolute(fs::path(base_dir) / p);
  return p.lexically_normal().string();
}

/// The same directory however it is spelled ("out/a", "out/a/", "./out/a").
std::string Key(const std::string& absolute) {
  std::string key = absolute;
  while (key.size() > 1 && key.back() == '/') key.pop_back();
  return key;
}

/// Throws when a flag repeats what the columns give.
void CheckFlags(const std::vector<std::string>& args, const std::string& path, int line) {
  for (const std::string& arg : args) {
    if (arg == "--out" || arg == "-o" || arg.rfind("--out=", 0) == 0) {
      throw InputError(path, line, "'" + Excerpt(arg, 40) + "': OUT_DIR is the second column, not a flag");
    }
    if (arg == "--sequence" || arg.rfind("--sequence=", 0) == 0) {
      throw InputError(path, line, "'" + Excerpt(arg, 40) + "': SEQ_DIR is the first column, not a flag");
    }
  }
  // A word after the columns that is no flag's value would be a second sequence.
  if (!args.empty() && args.front().rfind("-", 0) != 0) {
    throw InputError(path, line, "'" + Excerpt(args.front(), 40) +
                                     "' after SEQ_DIR OUT_DIR is not a flag (expected --flag [value] ...)");
  }
}

}  // namespace

Manifest ParseManifest(const std::string& text, const std::string& path, const std::string& base_dir) {
  Manifest manifest;
  manifest.path = path;
  std::map<std::string, int> line_of_output;
  std::istringstream in(text);
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    if (line.size() > kMaxManifestLineBytes) {
      throw InputError(path, line_no, "line longer than " + std::to_string(kMaxManifestLineBytes) + " bytes");
    }
    std::vector<std::string> words;
    try {
      words = SplitShellWords(line);
    } catch (const Error& e) {
      throw InputError(path, line_no, e.what());
    }
    if (words.empty()) continue;  // blank or comment
    if (words.size() < 2) {
      throw InputError(path, line_no, "expected 'SEQ_DIR OUT_DIR [semap map flags...]', got '" + Excerpt(Trim(line), 60) + "'");
    }
    if (static_cast<int>(manifest.entries.size()) >= kMaxManifestEntries) {
      throw InputError(path, line_no, "more than " + std::to_string(kMaxManifestEntries) + " sequences");
    }
    ManifestEntry entry;
    entry.line = line_no;
    entry.sequence = words[0];
    entry.output = words[1];
    entry.sequence_dir = Absolute(words[0], base_dir);
    entry.out_dir = Absolute(words[1], base_dir);
    entry.map_args.assign(words.begin() + 2, words.end());
    CheckFlags(entry.map_args, path, line_no);
    const auto [it, fresh] = line_of_output.emplace(Key(entry.out_dir), line_no);
    if (!fresh) {
      throw InputError(path, line_no, "output " + Excerpt(entry.output, 60) + " is also line " +
                                          std::to_string(it->second) + "'s: each run needs its own");
    }
    manifest.entries.push_back(std::move(entry));
  }
  if (manifest.entries.empty()) throw InputError(path, "no sequences (every line is blank or a comment)");
  return manifest;
}

Manifest ReadManifest(const std::string& path) {
  std::ifstream in = OpenText(path, "manifest");
  std::ostringstream text;
  text << in.rdbuf();
  const fs::path parent = fs::path(path).parent_path();
  return ParseManifest(text.str(), path, parent.empty() ? "." : parent.string());
}

Manifest ManifestOfFolder(const std::string& dir, const std::string& out_root) {
  Manifest manifest;
  manifest.path = dir;
  const std::string root = Key(Absolute(out_root, "."));
  std::vector<fs::path> folders;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || name[0] == '.' || !entry.is_directory(ec)) continue;
    if (Key(Absolute(entry.path().string(), ".")) == root) continue;
    if (static_cast<int>(folders.size()) >= kMaxManifestEntries) {
      throw InputError(dir, "more than " + std::to_string(kMaxManifestEntries) + " sequences");
    }
    folders.push_back(entry.path());
  }
  if (ec) throw InputError(dir, "cannot list: " + ec.message());
  if (folders.empty()) throw InputError(dir, "no sequence folders in it");
  std::sort(folders.begin(), folders.end());
  for (const fs::path& folder : folders) {
    ManifestEntry entry;
    entry.sequence = folder.string();
    entry.output = (fs::path(out_root) / folder.filename()).string();
    entry.sequence_dir = Absolute(entry.sequence, ".");
    entry.out_dir = Absolute(entry.output, ".");
    manifest.entries.push_back(std::move(entry));
  }
  return manifest;
}

std::vector<std::string> MapCommand(const ManifestEntry& entry, const std::string& binary,
                                    const std::vector<std::string>& common_args) {
  std::vector<std::string> argv = {binary, "map", entry.sequence_dir, "--out", entry.out_dir};
  argv.insert(argv.end(), common_args.begin(), common_args.end());
  argv.insert(argv.end(), entry.map_args.begin(), entry.map_args.end());
  return argv;
}

}  // namespace semap
