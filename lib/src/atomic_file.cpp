#include "semap/atomic_file.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "semap/error.hpp"

namespace semap {

namespace fs = std::filesystem;

namespace {

std::string TempName(const std::string& path) {
  return path + ".tmp." + std::to_string(::getpid());
}

void RenameOrThrow(const std::string& from, const std::string& to) {
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec) {
    fs::remove(from, ec);
    throw Error("cannot write " + to + ": " + ec.message());
  }
}

}  // namespace

void WriteFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::string tmp = TempName(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error("cannot write " + path + ": cannot create " + tmp);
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

void WriteViaTempFile(const std::string& path,
                      const std::function<void(const std::string&)>& write) {
  const std::string tmp = TempName(path);
  try {
    write(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  if (!fs::exists(tmp)) throw Error("cannot write " + path);
  RenameOrThrow(tmp, path);
}

OutputDir::OutputDir(const std::string& final_dir) : final_(final_dir) {
  if (final_.empty()) throw UsageError("--out", "output directory is empty");
  while (final_.size() > 1 && final_.back() == '/') final_.pop_back();
  std::error_code ec;
  if (fs::exists(final_, ec)) {
    if (!fs::is_directory(final_, ec)) {
      throw UsageError("--out", final_ + " exists and is not a directory");
    }
    const bool empty = fs::is_empty(final_, ec);
    const bool previous_result = fs::exists(fs::path(final_) / "summary.json", ec);
    if (!empty && !previous_result) {
      throw UsageError("--out", final_ +
                                    " exists and is not a semap output (no summary.json); "
                                    "refusing to replace it");
    }
  }
  const fs::path parent = fs::absolute(fs::path(final_)).parent_path();
  fs::create_directories(parent, ec);
  if (ec) throw Error("cannot create " + parent.string() + ": " + ec.message());
  staging_ = final_ + ".partial-" + std::to_string(::getpid());
  fs::remove_all(staging_, ec);
  fs::create_directories(staging_, ec);
  if (ec) throw Error("cannot create " + staging_ + ": " + ec.message());
}

OutputDir::~OutputDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

std::string OutputDir::Path(const std::string& relative) const {
  const fs::path p = fs::path(staging_) / relative;
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  if (ec) throw Error("cannot create " + p.parent_path().string() + ": " + ec.message());
  return p.string();
}

void OutputDir::Commit() {
  std::error_code ec;
  // Move the previous result aside first so that `final_` is never a mix.
  const std::string old = final_ + ".old-" + std::to_string(::getpid());
  const bool had_old = fs::exists(final_, ec);
  if (had_old) {
    fs::rename(final_, old, ec);
    if (ec) throw Error("cannot replace " + final_ + ": " + ec.message());
  }
  fs::rename(staging_, final_, ec);
  if (ec) {
    if (had_old) fs::rename(old, final_, ec);
    throw Error("cannot move the result into " + final_ + ": " + ec.message());
  }
  committed_ = true;
  if (had_old) fs::remove_all(old, ec);
}

}  // namespace semap
