// Child processes without a shell: posix_spawn of an argument vector, its
// stdout and stderr into a log file (or inherited), stdin from /dev/null.
// A ChildProcess owns its process: destroying a running one stops it
// (SIGTERM, then SIGKILL after a grace period) and reaps it.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

namespace semap {

/// How a child ended.
struct ChildExit {
  int exit_code = 0;  ///< the exit status (when not signalled)
  int signal = 0;     ///< the signal that ended it (0: it exited)
  bool ok() const { return signal == 0 && exit_code == 0; }
};

class ChildProcess {
 public:
  /// Starts the program at path `program` (PATH is not searched) with
  /// `argv` (argv[0] is what the child sees as its name). `log_path`
  /// non-empty: stdout and stderr are written to it (created or truncated).
  /// Throws Error naming the program when it cannot be started.
  ChildProcess(const std::string& program, const std::vector<std::string>& argv, const std::string& log_path);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// How it ended, once it has; nullopt while it runs (never blocks).
  std::optional<ChildExit> Poll();
  /// Sends `signal` unless it has ended.
  void Signal(int signal);
  /// Waits for the end; sends SIGKILL when `grace_s` passes first.
  ChildExit Wait(double grace_s);
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  std::optional<ChildExit> exit_;
};

/// The error a failed run reports: its last "semap: ..." line of stderr
/// (without the prefix) from the end of `log_path` (at most the last 64 KiB
/// are read), else its last non-empty line, with "(exit code N)" or
/// "(killed by signal N)" appended.
std::string ChildError(const ChildExit& exit, const std::string& log_path);

}  // namespace semap
