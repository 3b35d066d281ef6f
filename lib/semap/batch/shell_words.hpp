// Command lines as POSIX sh writes them, for manifests and printed commands:
// words split at blanks, with 'single quotes' (literal), "double quotes"
// (backslash escapes \" \\ \$ \`) and a backslash outside quotes; a '#' that
// starts a word starts a comment. No expansion of any kind.
#pragma once

#include <string>
#include <vector>

namespace semap {

/// The words of `line`. Throws Error ("unterminated ' quote", "a backslash
/// ends the line") when the line does not close.
std::vector<std::string> SplitShellWords(const std::string& line);

/// `word` as one sh word: unchanged when it holds only [A-Za-z0-9_@%+=:,./-]
/// and is not empty, else in single quotes (a quote becomes '\'').
/// SplitShellWords reads it back unchanged.
std::string ShellQuote(const std::string& word);

/// The words quoted and joined by single spaces.
std::string ShellCommand(const std::vector<std::string>& words);

}  // namespace semap
