// Atomic outputs: every file is written to a temporary name in the same
// directory and renamed into place, so an interrupted run never leaves a
// truncated file; an output directory is assembled in a staging directory and
// moved into place only when complete.
#pragma once

#include <functional>
#include <iosfwd>
#include <string>

namespace semap {

/// Calls `write` with a stream on "<path>.tmp.<pid>", flushes, checks the
/// stream and renames it to `path`. Throws Error with the path on failure
/// (the temporary file is removed).
void WriteFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& write);

void WriteTextAtomic(const std::string& path, const std::string& text);

/// Writes through a function that takes a file name (e.g. PCL's writers):
/// `write(tmp_path)` must create the file; it is then renamed to `path`.
void WriteViaTempFile(const std::string& path, const std::function<void(const std::string&)>& write);

/// An output directory built in "<final>.partial-<pid>" and moved to `final`
/// by Commit(). An existing `final` is replaced only if it is empty or holds a
/// previous semap result (a summary.json); otherwise the constructor throws
/// UsageError. Without Commit() the staging directory is removed.
class OutputDir {
 public:
  explicit OutputDir(const std::string& final_dir);
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  /// Path of `relative` inside the staging directory; creates parent folders.
  std::string Path(const std::string& relative) const;
  const std::string& final_dir() const { return final_; }
  void Commit();

 private:
  std::string final_;
  std::string staging_;
  bool committed_ = false;
};

}  // namespace semap
