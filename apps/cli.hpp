// Shared command-line plumbing of the semap executable: option parsing with
// --help/--config, usage errors, and the progress line on stderr.
#pragma once

#include <boost/program_options.hpp>
#include <chrono>
#include <sstream>
#include <string>
#include <vector>

#include "semap/base/settings.hpp"

namespace semap::cli {

namespace po = boost::program_options;

/// Exit codes of every subcommand.
enum ExitCode { kOk = 0, kRuntimeError = 1, kUsageError = 2 };

struct Command {
  std::string name;      ///< "map", "synth", "eval semantic", ...
  std::string synopsis;  ///< one line: "semap map SEQ_DIR [options]"
  std::string examples;  ///< lines printed after the options by --help
  /// The flag of the settings file ("key = value" lines); classify and
  /// detect call it --settings, since their --config is the network's.
  std::string settings_flag = "config";
};

/// Parses argv (argv[0] is the subcommand) against `options` and the
/// positional arguments; adds --help, --quiet and --config FILE (a
/// Boost.ProgramOptions "key = value" file; command-line flags override it).
/// Returns false when --help was printed. Throws UsageError on bad usage.
bool Parse(const Command& command, po::options_description& options,
           const po::positional_options_description& positional, int argc, char** argv,
           po::variables_map& vm);

/// An option bound to `field` whose default is the field's current value,
/// shown in --help as written ("0.4", not "0.40000000000000002").
template <typename T>
po::typed_value<T>* Bound(T* field) {
  std::ostringstream text;
  text << *field;
  return po::value(field)->default_value(*field, text.str());
}

/// The value of `flag` ("--preset") on the command line ("--preset X" or
/// "--preset=X"; the last one wins), or "" when it is not given. Read before
/// Parse(), so that a preset can set the defaults that flags override.
std::string PeekFlag(int argc, char** argv, const std::string& flag);

/// SIGINT or SIGTERM received: the run stops at the next frame boundary.
struct Interrupted {
  int signal;
};

/// Installs the SIGINT/SIGTERM handlers (a second signal ends the process at
/// once, as without them).
void InstallInterruptHandlers();

/// Throws Interrupted once a signal has arrived.
void ThrowIfInterrupted();

/// Prints "semap: <message>" to stderr.
void PrintError(const std::string& message);

/// Prints "semap: note: <message>" to stderr.
void PrintNote(const std::string& message);

/// A progress line on stderr ("frames 120/630  48.1 frames/s  ETA 10 s"),
/// redrawn at most every 0.2 s; silent when quiet or when stderr is not a
/// terminal, except for the final line. Update() is a frame boundary: it
/// throws Interrupted after SIGINT/SIGTERM.
class Progress {
 public:
  Progress(std::string what, int total, bool quiet);
  void Update(int done);
  void Finish();

 private:
  std::string what_;
  int total_;
  bool quiet_;
  bool tty_;
  int done_ = 0;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

/// Subcommand entry points (argv[0] is the subcommand name).
int RunMap(int argc, char** argv);
int RunSynth(int argc, char** argv);
int RunEval(int argc, char** argv);
int RunGrid(int argc, char** argv);
int RunRender(int argc, char** argv);
int RunQuery(int argc, char** argv);
int RunObjects(int argc, char** argv);
int RunClassify(int argc, char** argv);
int RunDetect(int argc, char** argv);
int RunBatch(int argc, char** argv);

}  // namespace semap::cli

namespace semap::cli {

/// One option per row of `table`, bound to the row's field: its default is
/// the field's current value, shown as written ("0.4"); the unit is appended
/// to the help ("[m]"). Choices and lists are parsed into their field by
/// po::notify (a bad name is the row's UsageError).
void AddSettings(po::options_description& options, const SettingTable& table);

/// The rows of `table` whose flags are not in `minus` (for --help groups).
SettingTable Except(const SettingTable& table, const SettingTable& minus);

/// The run's configuration as a --config file: a comment line, then the
/// options given in `vm` (not defaulted) that are not settings (the inputs: sequence, --out,
/// --labels, --camera, ...) except --config, --help and --quiet, then every
/// setting of `table` with its current value (SettingsIni).
std::string ConfigText(const po::variables_map& vm, const SettingTable& table);

/// Splits repeated and comma-separated list flags ("--keep a,b --keep c").
std::vector<std::string> SplitList(const std::vector<std::string>& values);

}  // namespace semap::cli
