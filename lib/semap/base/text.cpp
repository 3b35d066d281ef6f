#include "semap/base/text.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <istream>

#include "semap/base/error.hpp"

namespace semap {

size_t Utf8CharLength(const std::string& text, size_t i) {
  const unsigned char c = static_cast<unsigned char>(text[i]);
  const size_t n = c >= 0xC2 && c <= 0xDF ? 2 : c >= 0xE0 && c <= 0xEF ? 3 : c >= 0xF0 && c <= 0xF4 ? 4 : 0;
  if (n == 0 || i + n > text.size()) return 0;
  for (size_t k = 1; k < n; ++k) {
    if ((static_cast<unsigned char>(text[i + k]) & 0xC0) != 0x80) return 0;
  }
  return n;
}

std::string Excerpt(const std::string& text, size_t max_bytes) {
  std::string out;
  size_t i = 0;
  while (i < text.size() && out.size() < max_bytes) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += text[i++];
    } else if (const size_t n = c >= 0x80 ? Utf8CharLength(text, i) : 0; n > 0) {
      out += text.substr(i, n);
      i += n;
    } else {
      out += '?';
      ++i;
    }
  }
  return i < text.size() ? out + "..." : out;
}

void SkipByteOrderMark(std::istream& in, const std::string& path) {
  const int first = in.peek();
  if (first == 0xEF) {
    char mark[3] = {};
    in.read(mark, 3);
    if (in.gcount() == 3 && mark[1] == '\xBB' && mark[2] == '\xBF') return;
    in.clear();
    in.seekg(0);
  } else if (first == 0xFE || first == 0xFF || first == 0) {
    char mark[2] = {};
    in.read(mark, 2);
    const bool utf16 = in.gcount() == 2 && ((mark[0] == '\xFE' && mark[1] == '\xFF') ||
                                            (mark[0] == '\xFF' && mark[1] == '\xFE'));
    if (utf16 || (mark[0] == 0 && mark[1] == 0)) {
      throw InputError(path, 1, "the file is UTF-16 or UTF-32 text (it starts with a byte-order mark); save it as UTF-8");
    }
    in.clear();
    in.seekg(0);
  }
}

namespace {

/// "a trajectory", "an objects file".
std::string WithArticle(const std::string& what) {
  const bool vowel = !what.empty() && std::string("aeiou").find(what[0]) != std::string::npos;
  return (vowel ? "an " : "a ") + what;
}

}  // namespace

void RequireRegularFile(const std::string& path, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const int err = errno;
    throw InputError(path, err == ENOENT ? what + " is missing"
                                         : "cannot open " + what + ": " + std::strerror(err));
  }
  if (S_ISDIR(st.st_mode)) throw InputError(path, "is a directory, not " + WithArticle(what));
  if (!S_ISREG(st.st_mode)) {
    throw InputError(path, "is not a regular file (a FIFO or device?), not " + WithArticle(what));
  }
}

std::ifstream OpenText(const std::string& path, const std::string& what) {
  RequireRegularFile(path, what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open " + what + ": " + std::strerror(errno));
  SkipByteOrderMark(in, path);
  return in;
}

std::string Trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(" \t\r") - first + 1);
}

}  // namespace semap
