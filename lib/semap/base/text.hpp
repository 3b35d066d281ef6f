// Text of outside input as semap quotes it and reads it: excerpts safe to
// print in a one-line message (printable, valid UTF-8, bounded length), and
// the byte-order marks that editors put at the start of text files.
#pragma once

#include <fstream>
#include <string>

namespace semap {

/// Length of the valid UTF-8 sequence of a non-ASCII character starting at
/// `text[i]` (2 to 4), or 0 when the bytes there are not one.
size_t Utf8CharLength(const std::string& text, size_t i);

/// `text` for a message: control characters and invalid UTF-8 become '?',
/// and more than `max_bytes` bytes are cut with "..." appended.
std::string Excerpt(const std::string& text, size_t max_bytes = 80);

/// `text` without leading and trailing spaces, tabs and carriage returns.
std::string Trim(const std::string& text);

/// Skips a UTF-8 byte-order mark at the start of `in`. A UTF-16 or UTF-32
/// mark is an InputError naming `path`: semap reads UTF-8 (or ASCII) text.
void SkipByteOrderMark(std::istream& in, const std::string& path);

}  // namespace semap

namespace semap {

/// Opens an input text file for reading: it must exist and be a regular file
/// (a directory or a FIFO is an InputError, never a read that blocks or
/// finds nothing); a UTF-8 byte-order mark is skipped (see SkipByteOrderMark).
/// `what` names the file in messages ("labels file").
std::ifstream OpenText(const std::string& path, const std::string& what);

/// The check of OpenText without opening: throws InputError unless `path` is
/// an existing regular file (after following links).
void RequireRegularFile(const std::string& path, const std::string& what);

}  // namespace semap
