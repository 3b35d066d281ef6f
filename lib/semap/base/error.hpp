// Error types of the semap library. The library never prints or exits: it
// throws one of these, and the CLI maps UsageError to exit code 2 and every
// other semap::Error to exit code 1.
#pragma once

#include <stdexcept>
#include <string>

namespace semap {

/// A runtime failure (I/O, corrupt input). what() is the full message.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad content in an input file: the message names the file and, when known,
/// the 1-based line ("labels.csv:12: probability is NaN").
class InputError : public Error {
 public:
  InputError(const std::string& path, int line, const std::string& reason);
  InputError(const std::string& path, const std::string& reason);
  const std::string& path() const { return path_; }
  int line() const { return line_; }

 private:
  std::string path_;
  int line_ = 0;
};

/// An invalid configuration value: the message names the field or flag.
class UsageError : public Error {
 public:
  UsageError(const std::string& field, const std::string& reason);
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

}  // namespace semap
