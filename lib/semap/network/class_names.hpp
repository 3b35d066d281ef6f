// A network's class list: one class per line of a text file, in output
// order ("tench, Tinca tinca"). semap names each class by the text before
// the first comma ("tench"); a name that occurs more than once is made
// unique by appending its 0-based class index to every occurrence
// ("crane 134", "crane 517"), so labels.csv headers stay one name per column;
// should that equal another class's name, the later one takes its index again.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace semap {

/// The lines of a classes file, trimmed; `path` may also name a bundled
/// list ("imagenet-1k", "coco-80", "voc-20") when no such file exists.
/// Throws InputError naming the file (and line) when it is missing, not a
/// regular file, empty, has more than 10^6 classes, or has a blank line
/// before its last class (trailing blank lines are ignored).
std::vector<std::string> ReadNetworkClasses(const std::string& path);

/// The class list read from `in`; `path` names it in messages.
std::vector<std::string> ParseNetworkClasses(std::istream& in, const std::string& path);

/// The label names of `classes` (see above); a line whose text before the
/// first comma is empty becomes "class <index>".
std::vector<std::string> ClassNames(const std::vector<std::string>& classes);

}  // namespace semap
