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

namespace semap::cli {

/// Adds the options of a classifier to `options`, with its flags prefixed
/// by `prefix` ("" or "classifier-"). The preset named by --<prefix>preset in
/// argv (if any) is applied to `config` first. Returns the settings rows.
SettingTable AddClassifierOptions(po::options_description& options, ClassifierConfig& config,
                                  const std::string& prefix, int argc, char** argv);

/// The same for a detector ("" or "detector-").
SettingTable AddDetectorOptions(po::options_description& options, DetectorConfig& config, const std::string& prefix,
                                int argc, char** argv);

/// Throws UsageError unless the network's classes are given (a file, a
/// bundled list, or a preset's).
void RequireClasses(const std::string& classes, const std::string& prefix);

}  // namespace semap::cli
