// semap batch: many `semap map` runs from one manifest (or a folder of
// sequences), run here as child processes of this binary, printed as
// commands for another launcher (GNU parallel, a cluster's), run one at a
// time (--only K, a Slurm array task), and gathered into one summary table.
#include <stdlib.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <thread>

#include "cli.hpp"
#include "semap/base/error.hpp"
#include "semap/batch/job_runner.hpp"
#include "semap/batch/manifest.hpp"
#include "semap/batch/shell_words.hpp"
#include "semap/batch/summary_table.hpp"

namespace semap::cli {

namespace {

namespace fs = std::filesystem;

constexpr const char* kExamples =
    "  semap batch runs.txt -j 2 --summary results.csv         # runs.txt: SEQ_DIR OUT_DIR [map flags] per line\n"
    "  semap batch recordings/ --out-root out --map-flags '--poses groundtruth' --summary out/all.csv\n"
    "  semap batch runs.txt --print-commands | parallel -j 4    # GNU parallel (or any launcher)\n"
    "  semap batch runs.txt --collect --summary results.csv     # the table after such a run\n"
    "  semap batch runs.txt --only $SLURM_ARRAY_TASK_ID         # one line (scripts/slurm/semap-array.sbatch)\n";

/// A temporary folder for the children's logs, removed with everything in it.
class LogDir {
 public:
  LogDir() {
    std::string pattern = (fs::temp_directory_path() / "semap-batch-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) throw Error("cannot create a folder for the logs under " + pattern);
    path_ = pattern;
  }
  ~LogDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  LogDir(const LogDir&) = delete;
  LogDir& operator=(const LogDir&) = delete;
  std::string Log(size_t index) const { return (path_ / (std::to_string(index) + ".log")).string(); }

 private:
  fs::path path_;
};

/// "line 4 (seq/a)" or, from a folder, "seq/a".
std::string Where(const RunResult& r) {
  return r.line > 0 ? "line " + std::to_string(r.line) + " (" + r.sequence + ")" : r.sequence;
}

/// Throws UsageError when the summary would land inside a run's output
/// (that output could then never be replaced).
void RequireSummaryOutside(const std::string& summary, const Manifest& manifest) {
  const fs::path file = fs::absolute(summary).lexically_normal();
  for (const ManifestEntry& e : manifest.entries) {
    const fs::path dir = fs::path(e.out_dir).lexically_normal();
    const auto [end, _] = std::mismatch(dir.begin(), dir.end(), file.begin(), file.end());
    if (end == dir.end() || (std::next(end) == dir.end() && end->empty())) {
      throw UsageError("--summary", summary + " lies inside the output " + e.output + " of a run");
    }
  }
}

/// True when `args` set the thread count (--threads, or a --config file that may).
bool SetsThreads(const std::vector<std::string>& args) {
  for (const std::string& a : args) {
    if (a == "--threads" || a.rfind("--threads=", 0) == 0 || a == "--config" || a.rfind("--config=", 0) == 0) {
      return true;
    }
  }
  return false;
}

/// Runs the selected entries; returns their rows. With more runs at once
/// than half the cores, each run whose flags do not set --threads gets
/// cores / runs-at-once threads (at least 1), so the runs do not fight for
/// the cores (the maps do not depend on the thread count).
std::vector<RunResult> RunSelected(const Manifest& manifest, const std::vector<int>& selected,
                                   const std::vector<std::string>& common_args, int jobs, bool quiet) {
  // /proc/self/exe: the children run this very binary, even when its file is
  // replaced (rebuilt) while the batch runs.
  const std::string binary = fs::read_symlink("/proc/self/exe").string();
  const bool single = selected.size() == 1;  // its output goes straight to ours (a Slurm task's log)
  LogDir logs;
  std::vector<Job> work;
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const int at_once = std::min(jobs, static_cast<int>(selected.size()));
  const bool share_cores = at_once > std::max(1, cores / 2);
  for (const int index : selected) {
    std::vector<std::string> argv = MapCommand(manifest.entries[index - 1], binary, common_args);
    if (share_cores && !SetsThreads(argv)) {
      argv.push_back("--threads");
      argv.push_back(std::to_string(std::max(1, cores / at_once)));
    }
    work.push_back({"/proc/self/exe", argv, single ? "" : logs.Log(index)});
  }
  Progress progress("sequences", static_cast<int>(work.size()), quiet || single);
  JobRunnerConfig config;
  config.parallel = jobs;
  const std::vector<JobOutcome> outcomes = RunJobs(work, config, [&](int done, int) {
    ThrowIfInterrupted();
    progress.Update(done);
  });
  progress.Finish();
  std::vector<RunResult> rows;
  for (size_t i = 0; i < selected.size(); ++i) {
    const ManifestEntry& entry = manifest.entries[selected[i] - 1];
    rows.push_back(outcomes[i].exit.ok() ? ReadRunResult(entry, selected[i])
                                         : FailedRunResult(entry, selected[i], outcomes[i].error));
  }
  return rows;
}

}  // namespace

int RunBatch(int argc, char** argv) {
  std::string manifest_path, summary_path, out_root, map_flags;
  int jobs = std::max(1, static_cast<int>(std::thread::hardware_concurrency() / 2));
  int only = 0;
  po::options_description options("semap batch options");
  options.add_options()
      ("manifest", po::value(&manifest_path)->required()->value_name("FILE|DIR"),
       "manifest: one run per line, 'SEQ_DIR OUT_DIR [semap map flags...]' (sh quoting, # comments, paths "
       "relative to the manifest); or a folder whose subdirectories are sequences (with --out-root)")
      ("jobs,j", Bound(&jobs),
       "runs at once (default: 1 per 2 cores, each keeping its own threads; more than that: each run without "
       "--threads or --config gets cores / N threads)")
      ("summary", po::value(&summary_path)->value_name("FILE"),
       "write the summary table: CSV to FILE, Markdown to FILE.md")
      ("out-root", po::value(&out_root)->value_name("DIR"), "a folder of sequences: the outputs go to DIR/NAME")
      ("map-flags", po::value(&map_flags)->value_name("FLAGS"),
       "semap map flags for every run, before the line's own (sh quoting; a flag may not be given twice)")
      ("print-commands", po::bool_switch(), "print one complete semap map command per run and exit")
      ("only", po::value(&only)->value_name("K"), "run the K-th run of the manifest only (1-based; job arrays)")
      ("collect", po::bool_switch(), "run nothing: build the summary from the output directories");
  po::positional_options_description positional;
  positional.add("manifest", 1);
  po::variables_map vm;
  const Command command{"batch", "semap batch MANIFEST [-j N] [--summary FILE] [options]", kExamples};
  if (!Parse(command, options, positional, argc, argv, vm)) return kOk;
  const bool print_commands = vm["print-commands"].as<bool>(), collect = vm["collect"].as<bool>();
  const bool quiet = vm["quiet"].as<bool>();
  if (jobs < 1) throw UsageError("-j", "must be at least 1, got " + std::to_string(jobs));
  if (print_commands && collect) throw UsageError("--collect", "cannot be given with --print-commands");
  if (collect && summary_path.empty()) throw UsageError("--collect", "needs --summary FILE");

  std::error_code ec;
  const bool folder = fs::is_directory(manifest_path, ec);
  if (folder && out_root.empty()) throw UsageError("--out-root", "is needed when MANIFEST is a folder of sequences");
  if (!folder && !out_root.empty()) throw UsageError("--out-root", "is only for a folder of sequences");
  const Manifest manifest = folder ? ManifestOfFolder(manifest_path, out_root) : ReadManifest(manifest_path);
  std::vector<std::string> common_args;
  try {
    common_args = SplitShellWords(map_flags);
  } catch (const Error& e) {
    throw UsageError("--map-flags", e.what());
  }
  const int count = static_cast<int>(manifest.entries.size());
  if (vm.count("only") && (only < 1 || only > count)) {
    throw UsageError("--only", std::to_string(only) + " is out of range: " + manifest_path + " has " +
                                   std::to_string(count) + " runs (1.." + std::to_string(count) + ")");
  }
  std::vector<int> selected;
  for (int k = 1; k <= count; ++k) {
    if (!vm.count("only") || k == only) selected.push_back(k);
  }

  if (print_commands) {
    const std::string binary = fs::read_symlink("/proc/self/exe").string();
    for (const int k : selected) std::cout << ShellCommand(MapCommand(manifest.entries[k - 1], binary, common_args)) << "\n";
    return kOk;
  }
  if (!summary_path.empty()) {
    RequireSummaryOutside(summary_path, manifest);
    if (const std::string why = WhyNotWritable(summary_path); !why.empty()) throw UsageError("--summary", why);
  }

  std::vector<RunResult> rows;
  if (collect) {
    for (const int k : selected) rows.push_back(ReadRunResult(manifest.entries[k - 1], k));
  } else {
    try {
      rows = RunSelected(manifest, selected, common_args, jobs, quiet);
    } catch (const Interrupted& e) {
      PrintError(std::string("interrupted by ") + (e.signal == SIGINT ? "SIGINT" : "SIGTERM") +
                 ": the running sequences were stopped (they wrote nothing); finished ones are complete");
      return 128 + e.signal;
    }
  }
  if (!summary_path.empty()) WriteSummary(summary_path, MakeSummaryTable(rows));

  int failed = 0;
  for (const RunResult& r : rows) {
    if (r.ok) continue;
    ++failed;
    PrintError(Where(r) + ": " + r.error);
  }
  std::cout << rows.size() << (rows.size() == 1 ? " run: " : " runs: ") << rows.size() - failed << " ok, " << failed
            << " failed";
  if (!summary_path.empty()) std::cout << "; summary in " << summary_path << " and " << MarkdownPath(summary_path);
  std::cout << "\n";
  return failed > 0 ? kRuntimeError : kOk;
}

}  // namespace semap::cli
