#include "semap/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"

namespace semap {

namespace fs = std::filesystem;

namespace {

std::string TempName(const std::string& path) {
  return path + ".tmp." + std::to_string(::getpid());
}

/// The reason of a failed call: the error code's text, never "Success".
std::string Reason(const std::error_code& ec) {
  return ec ? ec.message() : std::string("unknown error");
}
std::string ErrnoReason() {
  return errno ? std::string(std::strerror(errno)) : std::string("unknown error");
}

void RenameOrThrow(const std::string& from, const std::string& to) {
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(from, ignored);
    throw Error("cannot write " + to + ": " + Reason(ec));
  }
}

}  // namespace

void WriteFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::string tmp = TempName(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error("cannot write " + path + ": " + ErrnoReason());
    try {
      write(out);
    } catch (...) {
      out.close();
      std::remove(tmp.c_str());
      throw;
    }
    out.flush();
    if (!out) {
      out.close();
      std::remove(tmp.c_str());
      throw Error("cannot write " + path + ": write failed (disk full?)");
    }
  }
  RenameOrThrow(tmp, path);
}

void WriteTextAtomic(const std::string& path, const std::string& text) {
  WriteFileAtomic(path, [&](std::ostream& out) { out << text; });
}

namespace {

std::string FileMarkerPath(const std::string& path) {
  const std::filesystem::path p(path);
  return (p.parent_path() / ("." + p.filename().string() + ".semap-output")).string();
}

std::string FileMarkerText(const std::string& command, const std::string& text) {
  const uint32_t crc = static_cast<uint32_t>(
      crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(text.data()), static_cast<uInt>(text.size())));
  std::ostringstream marker;
  marker << "semap-output-file " << kOutputMarkerVersion << "\ncommand " << command << "\nsize " << text.size()
         << "\ncrc32 " << crc << "\n";
  return marker.str();
}

}  // namespace

std::string WhyNotReplaceableFile(const std::string& path, const std::string& command) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(path, ec);
  if (!fs::exists(status)) return "";
  if (!fs::is_regular_file(status)) return path + " exists and is not a regular file";
  const std::string mine = path + " exists and semap " + command + " did not write it";
  const std::string marker_path = FileMarkerPath(path);
  if (!fs::is_regular_file(marker_path, ec) || fs::file_size(marker_path, ec) > 4096 || ec) return mine;
  std::ifstream marker_in(marker_path, std::ios::binary);
  if (!marker_in) return mine;
  std::stringstream marker;
  marker << marker_in.rdbuf();
  // The file must still hold exactly what the marker describes (at most 1 GB read).
  if (fs::file_size(path, ec) > (1u << 30) || ec) return mine;
  std::ifstream file_in(path, std::ios::binary);
  std::stringstream contents;
  contents << file_in.rdbuf();
  if (!file_in.good() && !file_in.eof()) return mine;

  const std::string expected = FileMarkerText(command, contents.str());
  if (marker.str() == expected) return "";
  // The marker's second line names the command that wrote the file.
  const std::string text = marker.str();
  const auto line = text.find("\ncommand ");
  const std::string writer = line == std::string::npos ? "" : text.substr(line + 9, text.find('\n', line + 9) - line - 9);
  if (writer != command) {
    return path + " was written by semap " + (writer.empty() ? "?" : Excerpt(writer, 40)) + ", not semap " + command;
  }
  return path + " was changed since semap " + command + " wrote it";
}

void RequireReplaceableFile(const std::string& path, const std::string& command, const std::string& flag) {
  if (const std::string why = WhyNotReplaceableFile(path, command); !why.empty()) {
    throw UsageError(flag, why + "; semap replaces only its own outputs: remove it or choose another file");
  }
}

void WriteOwnedFile(const std::string& path, const std::string& command, const std::string& text,
                    const std::string& flag) {
  RequireReplaceableFile(path, command, flag);
  WriteTextAtomic(path, text);
  WriteTextAtomic(FileMarkerPath(path), FileMarkerText(command, text));
}

void WriteViaTempFile(const std::string& path,
                      const std::function<void(const std::string&)>& write) {
  const std::string tmp = TempName(path);
  try {
    write(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  if (!fs::exists(tmp)) throw Error("cannot write " + path + ": the writer created no file");
  RenameOrThrow(tmp, path);
}

namespace {

constexpr const char* kPartialMarker = ".semap-partial";

struct Marker {
  int version = 0;
  std::string command;
  std::set<std::string> files;  ///< relative paths, '/'-separated
};

/// The marker of `dir`, or nullopt when it has none or it is not one of ours.
std::optional<Marker> ReadMarker(const fs::path& dir) {
  std::error_code ec;
  const fs::path path = dir / kOutputMarker;
  if (!fs::is_regular_file(fs::symlink_status(path, ec))) return std::nullopt;
  std::ifstream in(path);
  std::string magic;
  Marker m;
  if (!(in >> magic >> m.version) || magic != "semap-output" || m.version < 1 ||
      m.version > kOutputMarkerVersion) {
    return std::nullopt;
  }
  std::string key, line;
  while (in >> key && std::getline(in, line)) {
    if (!line.empty() && line[0] == ' ') line.erase(0, 1);
    if (key == "command") m.command = line;
    if (key == "file") m.files.insert(line);
  }
  if (m.command.empty()) return std::nullopt;
  return m;
}

/// Every regular file and link under `dir` as a relative path.
std::vector<std::string> FilesUnder(const fs::path& dir) {
  std::vector<std::string> files;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it) {
    if (!it->is_directory() || it->is_symlink()) files.push_back(it->path().lexically_relative(dir).generic_string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// "" when every entry under `dir` (relative prefix `prefix`) is listed in
/// `marker` or lies in a nested semap output; else the first foreign entry.
std::string ForeignEntry(const fs::path& dir, const std::string& prefix, const Marker& marker) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const std::string relative = prefix + name;
    if (prefix.empty() && name == kOutputMarker) continue;
    const bool is_dir = entry.is_directory(ec) && !entry.is_symlink(ec);
    if (!is_dir) {
      if (!marker.files.count(relative)) return relative;
      continue;
    }
    if (ReadMarker(entry.path())) {
      const std::string why = WhyNotReplaceable(entry.path().string(), "");
      if (!why.empty()) return relative + "/ (" + why + ")";
      continue;
    }
    const std::string inner = ForeignEntry(entry.path(), relative + "/", marker);
    if (!inner.empty()) return inner;
  }
  if (ec) return prefix + " (cannot list: " + ec.message() + ")";
  return "";
}

/// Removes a directory whose content is semap's: everything but the markers
/// first, so a run killed half-way leaves a directory that is still marked.
void RemoveOwned(const fs::path& dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name == kOutputMarker || name == kPartialMarker) continue;
    fs::remove_all(entry.path(), ec);
  }
  fs::remove(dir / kOutputMarker, ec);
  fs::remove(dir / kPartialMarker, ec);
  fs::remove(dir, ec);
}

bool IsWithin(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

fs::path Resolved(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path), ec);
  if (ec) p = fs::absolute(path).lexically_normal();
  std::string s = p.string();
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s;
}

/// An exclusive flock on a directory, held while it lives.
class DirLock {
 public:
  explicit DirLock(const fs::path& dir, bool wait) {
    fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC | O_NOFOLLOW);
    if (fd_ >= 0 && ::flock(fd_, LOCK_EX | (wait ? 0 : LOCK_NB)) != 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~DirLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;
  bool locked() const { return fd_ >= 0; }
  int Release() {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }

 private:
  int fd_ = -1;
};

/// Staging directories of runs on `final` ("<name>.partial-<pid>") in its
/// parent: a live run's is locked (Error: fail fast); a dead run's is
/// removed when it is provably semap's (empty, or marked).
void RemoveStaleStaging(const fs::path& final_path, const std::string& given) {
  const std::string prefix = final_path.filename().string() + ".partial-";
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(final_path.parent_path(), ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || name.size() == prefix.size() ||
        name.find_first_not_of("0123456789", prefix.size()) != std::string::npos) {
      continue;
    }
    if (!entry.is_directory(ec) || entry.is_symlink(ec)) continue;
    DirLock lock(entry.path(), false);
    if (!lock.locked()) {
      throw Error("another semap run (pid " + name.substr(prefix.size()) + ") is writing " + given +
                  "; wait for it to finish or choose another output directory");
    }
    const bool ours = fs::is_empty(entry.path(), ec) || fs::exists(entry.path() / kPartialMarker, ec) ||
                      WhyNotReplaceable(entry.path().string(), "").empty();
    if (ours) RemoveOwned(entry.path());
  }
}

std::string Quoted(const std::string& s) { return "'" + s + "'"; }

}  // namespace

std::string WhyNotReplaceable(const std::string& dir, const std::string& command) {
  std::error_code ec;
  if (fs::is_empty(dir, ec)) return "";
  const std::optional<Marker> marker = ReadMarker(dir);
  if (!marker) return "it holds files and no " + std::string(kOutputMarker) + " marker of a semap result";
  if (!command.empty() && marker->command != command) {
    return "it is the result of 'semap " + marker->command + "', not of 'semap " + command + "'";
  }
  const std::string foreign = ForeignEntry(dir, "", *marker);
  if (!foreign.empty()) return "it holds " + foreign + ", which semap did not write";
  return "";
}

std::string WhyNotFinished(const std::string& dir, const std::string& command) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) {
    const fs::path final_path = Resolved(dir);
    const std::string prefix = final_path.filename().string() + ".partial-";
    for (const auto& entry : fs::directory_iterator(final_path.parent_path(), ec)) {
      if (entry.path().filename().string().rfind(prefix, 0) == 0) {
        return "missing; " + entry.path().filename().string() + " beside it is a run that did not finish";
      }
    }
    return "missing";
  }
  if (!fs::is_directory(dir, ec)) return "not a directory";
  const std::optional<Marker> marker = ReadMarker(dir);
  if (!marker) return "partial: no " + std::string(kOutputMarker) + " marker (the run did not finish)";
  if (marker->command != command) return "the result of 'semap " + marker->command + "', not of 'semap " + command + "'";
  for (const std::string& file : marker->files) {
    if (!fs::exists(fs::path(dir) / file, ec)) return "partial: " + file + " is missing";
  }
  return "";
}

OutputDir::OutputDir(const std::string& final_dir, const OutputRules& rules) : given_(final_dir), rules_(rules) {
  const std::string& flag = rules_.flag;
  if (given_.empty()) throw UsageError(flag, "output directory is empty");
  final_ = Resolved(given_).string();
  const fs::path final_path(final_);
  if (final_path == final_path.root_path()) throw UsageError(flag, "refusing to write the root directory");
  for (const std::string& sealed : rules_.sealed) {
    const fs::path s = Resolved(sealed);
    if (IsWithin(final_path, s) || IsWithin(s, final_path)) {
      throw UsageError(flag, given_ + (final_path == s ? " is" : IsWithin(s, final_path) ? " contains" : " lies inside") +
                                 " the input " + sealed + "; choose an output directory outside it");
    }
  }
  for (const std::string& read : rules_.read) {
    const fs::path r = Resolved(read);
    if (IsWithin(r, final_path)) {
      throw UsageError(flag, given_ + (final_path == r ? " is " : " contains ") + Quoted(read) +
                                 ", which this command reads; choose another output directory");
    }
  }
  std::error_code ec;
  const auto status = fs::status(final_path, ec);
  if (fs::exists(status)) {
    if (!fs::is_directory(status)) throw UsageError(flag, given_ + " exists and is not a directory");
    const std::string why = WhyNotReplaceable(final_, rules_.command);
    if (!why.empty()) throw UsageError(flag, "refusing to replace " + given_ + ": " + why);
  }
  const fs::path parent = final_path.parent_path();
  fs::create_directories(parent, ec);
  if (ec) throw Error("cannot create " + parent.string() + ": " + Reason(ec));

  DirLock parent_lock(parent, true);
  RemoveStaleStaging(final_path, given_);
  staging_ = final_ + ".partial-" + std::to_string(::getpid());
  if (!fs::create_directory(staging_, ec) || ec) {
    throw Error("cannot create " + staging_ + ": " + (ec ? ec.message() : std::string("it exists")));
  }
  DirLock staging_lock(staging_, false);
  if (!staging_lock.locked()) {
    fs::remove(staging_, ec);
    throw Error("cannot lock " + staging_ + ": " + ErrnoReason());
  }
  staging_fd_ = staging_lock.Release();
  // Written in place, not through a temporary name: the directory must be
  // recognisable as semap's from the moment it holds anything.
  std::ofstream marker((fs::path(staging_) / kPartialMarker).string());
  marker << "semap-partial 1\npid " << ::getpid() << "\n";
  if (!marker.flush()) {
    RemoveOwned(staging_);
    ::close(staging_fd_);
    throw Error("cannot write " + staging_ + ": " + ErrnoReason());
  }
}

OutputDir::~OutputDir() {
  if (!committed_) RemoveOwned(staging_);
  if (staging_fd_ >= 0) ::close(staging_fd_);
}

std::string OutputDir::Path(const std::string& relative) const {
  const fs::path p = fs::path(staging_) / relative;
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  if (ec) throw Error("cannot create " + p.parent_path().string() + ": " + Reason(ec));
  return p.string();
}

void OutputDir::Commit() {
  // The marker lists every file of the result and is written last.
  std::ostringstream marker;
  marker << "semap-output " << kOutputMarkerVersion << "\ncommand " << rules_.command << "\n";
  for (const std::string& f : FilesUnder(staging_)) {
    if (f != kPartialMarker) marker << "file " << f << "\n";
  }
  WriteTextAtomic((fs::path(staging_) / kOutputMarker).string(), marker.str());
  std::error_code ec;
  fs::remove(fs::path(staging_) / kPartialMarker, ec);

  const fs::path final_path(final_);
  DirLock parent_lock(final_path.parent_path(), true);
  if (fs::exists(final_path, ec)) {
    // Checked again: the user may have put a file there during the run.
    const std::string why = WhyNotReplaceable(final_, rules_.command);
    if (!why.empty()) throw UsageError(rules_.flag, "refusing to replace " + given_ + ": " + why);
    // One atomic swap: the directory is always the old or the new result.
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, final_.c_str(), RENAME_EXCHANGE) != 0) {
      throw Error("cannot replace " + given_ + ": " + ErrnoReason());
    }
    committed_ = true;
    RemoveOwned(staging_);  // now the previous result
    return;
  }
  fs::rename(staging_, final_, ec);
  if (ec) throw Error("cannot move the result into " + given_ + ": " + Reason(ec));
  committed_ = true;
}

}  // namespace semap
