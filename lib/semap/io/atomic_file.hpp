// Atomic outputs: every file is written to a temporary name in the same
// directory and renamed into place, so an interrupted run never leaves a
// truncated file; an output directory is assembled in a staging directory and
// swapped into place only when complete. semap replaces only a directory it
// can prove it wrote: one whose marker file (.semap-output, written last)
// names the same command and lists every file the directory holds.
#pragma once

#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace semap {

/// Calls `write` with a stream on "<path>.tmp.<pid>", flushes, checks the
/// stream and renames it to `path`. Throws Error with the path on failure
/// (the temporary file is removed).
void WriteFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& write);

void WriteTextAtomic(const std::string& path, const std::string& text);

/// Writes through a function that takes a file name (e.g. PCL's writers):
/// `write(tmp_path)` must create the file; it is then renamed to `path`.
void WriteViaTempFile(const std::string& path, const std::function<void(const std::string&)>& write);

/// A single output file (semap classify's labels.csv): written atomically,
/// with a hidden marker beside it (".<name>.semap-output") that names the
/// command and the size and CRC-32 of what was written. semap replaces such a
/// file only while the marker vouches for it: same command, file unchanged.
/// Why `path` may not be replaced by `command` ("" = it may: it does not
/// exist, or its marker vouches for it).
std::string WhyNotReplaceableFile(const std::string& path, const std::string& command);

/// Throws UsageError(flag) naming `path` and why, unless `command` may
/// replace it (WhyNotReplaceableFile): a command checks its output files with
/// this before its work, so a refused file costs nothing.
void RequireReplaceableFile(const std::string& path, const std::string& command, const std::string& flag);

/// Writes `text` (any bytes) to `path` and its marker. Throws
/// UsageError(flag) when WhyNotReplaceableFile says no, Error on a failed
/// write.
void WriteOwnedFile(const std::string& path, const std::string& command, const std::string& text,
                    const std::string& flag = "--out");

/// The marker file of a semap output directory and its format version.
inline constexpr const char* kOutputMarker = ".semap-output";
inline constexpr int kOutputMarkerVersion = 1;

/// What an output directory must keep clear of.
struct OutputRules {
  std::string command;  ///< "map", "grid", "synth": only a result of the same command is replaced
  std::string flag = "--out";       ///< the flag that names the directory, for messages
  std::vector<std::string> sealed;  ///< may not be the output, contain it or lie inside it (the sequence)
  std::vector<std::string> read;    ///< may not be the output or lie inside it (files and folders read)
};

/// Why `dir` may not be replaced by a result of `command` ("" = it may: it is
/// empty, or every entry is listed by its marker or is itself a semap output).
std::string WhyNotReplaceable(const std::string& dir, const std::string& command);

/// Why `dir` is not a finished result of `command` ("" = it is: its marker
/// names `command` and every file the marker lists is there). Reads only.
std::string WhyNotFinished(const std::string& dir, const std::string& command);

/// An output directory built in "<final>.partial-<pid>" beside `final` and
/// swapped into place by Commit(). The constructor checks the rules (throws
/// UsageError naming the flag), fails fast with Error when another run is
/// writing the same directory, and removes stale staging directories of runs
/// that died. Without Commit() the staging directory is removed.
/// When `final` is a symbolic link, its target is replaced and the link kept.
class OutputDir {
 public:
  OutputDir(const std::string& final_dir, const OutputRules& rules);
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  /// Path of `relative` inside the staging directory; creates parent folders.
  std::string Path(const std::string& relative) const;
  /// The directory as the user named it.
  const std::string& final_dir() const { return given_; }
  /// Writes the marker (listing every file written), then swaps the staging
  /// directory into place and removes the previous result.
  void Commit();

 private:
  std::string given_;    // as named by the user
  std::string final_;    // absolute, with a symbolic link at the end resolved
  std::string staging_;
  OutputRules rules_;
  int staging_fd_ = -1;  // holds the flock that marks the run as alive
  bool committed_ = false;
};

}  // namespace semap
