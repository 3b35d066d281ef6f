// Shared plumbing of the libFuzzer targets: a directory private to the
// fuzzing process for the input files, and the rule every target checks: a
// parser fed arbitrary bytes returns or throws semap::Error; any other
// exception escaping it is a finding (the CLI must always give a semap:
// message), reported and turned into a crash.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace semap::fuzz {

/// A fresh directory for this process under $TMPDIR (else /dev/shm, else
/// /tmp), created on first use and removed at exit.
const std::string& ProcessDir();

/// Writes `size` bytes to ProcessDir()/relative (parent folders created);
/// returns the full path.
std::string WriteInput(const std::string& relative, const uint8_t* data, size_t size);

/// Writes a valid 4x3 8-bit color PNG and a 16-bit depth PNG (1 m at
/// depth_scale 1000) to the two paths.
void WriteImagePair(const std::string& color_path, const std::string& depth_path);

/// Runs `parse`; semap::Error is the expected result of bad input and is
/// swallowed; any other std::exception is printed with its type and aborts.
template <typename Parse>
void ExpectSemapErrorsOnly(Parse&& parse);

[[noreturn]] void AbortOnForeignException(const char* type, const char* what);

}  // namespace semap::fuzz

#include <exception>
#include <typeinfo>

#include "semap/base/error.hpp"

template <typename Parse>
void semap::fuzz::ExpectSemapErrorsOnly(Parse&& parse) {
  try {
    parse();
  } catch (const semap::Error&) {
    // Expected: bad input named with its file (and line).
  } catch (const std::exception& e) {
    AbortOnForeignException(typeid(e).name(), e.what());
  }
}
