// A batch manifest: the `semap map` runs of many sequences. A manifest file
// holds one run per line, "SEQ_DIR OUT_DIR [semap map flags...]" in sh
// quoting (shell_words.hpp), with '#' comments and blank lines; relative
// paths are relative to the manifest's folder. A folder of sequences is a
// manifest too: every subdirectory is one run, its output under an output
// root. Entries are numbered 1..N in order (for --only and job arrays).
#pragma once

#include <string>
#include <vector>

namespace semap {

struct ManifestEntry {
  int line = 0;                       ///< 1-based line in the manifest file (0: from a folder)
  std::string sequence;               ///< as written in the manifest (the folder's path for a folder)
  std::string output;                 ///< as written in the manifest
  std::string sequence_dir;           ///< absolute path of the sequence
  std::string out_dir;                ///< absolute path of the output directory
  std::vector<std::string> map_args;  ///< the line's semap map flags
};

struct Manifest {
  std::string path;                    ///< the manifest file or folder, as given
  std::vector<ManifestEntry> entries;  ///< in manifest order
};

/// Most entries a manifest may hold, and the longest line [bytes].
inline constexpr int kMaxManifestEntries = 100000;
inline constexpr size_t kMaxManifestLineBytes = 65536;

/// Parses manifest `text`; relative paths are resolved against `base_dir`,
/// messages name `path`. Throws InputError(path, line) for a line with fewer
/// than two words, an open quote, a flag the columns already give (--out, a
/// second sequence), an output directory another line also writes, a line
/// that is too long or too many entries; InputError(path) for no entries.
Manifest ParseManifest(const std::string& text, const std::string& path, const std::string& base_dir);

/// Reads and parses the manifest file `path` (its folder is the base).
Manifest ReadManifest(const std::string& path);

/// Every subdirectory of `dir` (sorted by name, hidden ones and `out_root`
/// itself skipped) as a run writing `out_root`/NAME. Throws InputError(dir)
/// when it has none, or more than kMaxManifestEntries.
Manifest ManifestOfFolder(const std::string& dir, const std::string& out_root);

/// The argument vector of entry's run: `binary` map SEQ --out OUT, then
/// `common_args` (flags of every run), then the line's flags.
std::vector<std::string> MapCommand(const ManifestEntry& entry, const std::string& binary,
                                    const std::vector<std::string>& common_args = {});

}  // namespace semap
