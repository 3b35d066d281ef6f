// The options of a network, shared by semap classify / detect (flags
// --model, --config, --preset, --size, ...) and by semap map's inline
// networks (--classifier MODEL, --classifier-config, --classifier-preset,
// --classifier-size, ...): a preset named on the command line sets the
// defaults, and the flags given override it.
#pragma once

#include <string>

#include "cli.hpp"
#include "semap/network/classifier.hpp"
#include "semap/network/detector.hpp"
#include "semap/io/sequence.hpp"

namespace semap::cli {

/// Adds the options of a classifier to `options`, with its flags prefixed
/// by `prefix` ("" or "classifier-"). The preset named by --<prefix>preset in
/// argv (if any) is applied to `config` first. Returns the settings rows.
SettingTable AddClassifierOptions(po::options_description& options, ClassifierConfig& config,
                                  const std::string& prefix, int argc, char** argv);

/// The same for a detector ("" or "detector-").
SettingTable AddDetectorOptions(po::options_description& options, DetectorConfig& config, const std::string& prefix,
                                int argc, char** argv);

/// What semap classify and detect share: the sequence, the file they write
/// and OpenCV's threads.
struct NetworkRun {
  std::string sequence_dir;
  std::string out_path;  ///< "" = SEQ/<default file>
  int threads = 2;
};

/// Adds SEQ_DIR (positional), --out and --threads.
void AddNetworkRunOptions(po::options_description& options, po::positional_options_description& positional,
                          NetworkRun& run, const std::string& default_file);

/// After Parse: checks --model, the classes and --threads, fills the default
/// --out, opens the sequence, refuses an --out that is not semap `command`'s
/// own (before the long run, not after it) and sets OpenCV's threads.
Sequence StartNetworkRun(NetworkRun& run, const std::string& command, const std::string& default_file,
                         const NetworkFiles& files, const std::string& classes);

/// Throws UsageError unless the network's classes are given (a file, a
/// bundled list, or a preset's).
void RequireClasses(const std::string& classes, const std::string& prefix);

}  // namespace semap::cli
