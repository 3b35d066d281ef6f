// Runs many commands as child processes, at most `parallel` at once, in
// order, going on past failures. Each job's output goes to its own log file
// (or to the caller's stdout/stderr); a failed job's error is read from it.
// Progress and interruption go through a callback called every poll: when it
// throws, the running children are stopped (SIGTERM, then SIGKILL after a
// grace period) and reaped before the exception leaves RunJobs.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "semap/batch/child_process.hpp"

namespace semap {

struct Job {
  std::string program;            ///< path of the program to run
  std::vector<std::string> argv;  ///< its arguments, argv[0] its name
  std::string log_path;           ///< "" = the child inherits stdout and stderr
};

struct JobOutcome {
  ChildExit exit;
  std::string error;    ///< "" when it succeeded, else ChildError's text
  double wall_s = 0.0;  ///< start to end [s]
};

struct JobRunnerConfig {
  int parallel = 1;          ///< jobs running at once, >= 1
  double poll_s = 0.02;      ///< time between checks of the children [s]
  double stop_grace_s = 10;  ///< time a stopped child has to end before SIGKILL [s]
};

/// Throws UsageError("-j") unless parallel >= 1.
void Validate(const JobRunnerConfig& config);

/// Runs every job; returns their outcomes in job order. `on_poll(done,
/// failed)` is called every poll (it may throw, see above). A job that cannot
/// be started counts as failed with that error.
std::vector<JobOutcome> RunJobs(const std::vector<Job>& jobs, const JobRunnerConfig& config,
                                const std::function<void(int done, int failed)>& on_poll);

}  // namespace semap
