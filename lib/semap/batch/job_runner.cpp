#include "semap/batch/job_runner.hpp"

#include <signal.h>

#include <chrono>
#include <memory>
#include <thread>

#include "semap/base/error.hpp"
#include "semap/base/stopwatch.hpp"

namespace semap {

namespace {

struct Running {
  size_t job = 0;
  std::unique_ptr<ChildProcess> child;
  Stopwatch clock;
};

/// The running children, stopped together when the runner unwinds.
class RunningSet {
 public:
  explicit RunningSet(double grace_s) : grace_s_(grace_s) {}
  ~RunningSet() {
    for (Running& r : running_) r.child->Signal(SIGTERM);
    for (Running& r : running_) r.child->Wait(grace_s_);
  }
  RunningSet(const RunningSet&) = delete;
  RunningSet& operator=(const RunningSet&) = delete;
  std::vector<Running>& items() { return running_; }

 private:
  std::vector<Running> running_;
  double grace_s_;
};

}  // namespace

void Validate(const JobRunnerConfig& config) {
  if (config.parallel < 1) throw UsageError("-j", "must be at least 1, got " + std::to_string(config.parallel));
  if (!(config.poll_s > 0.0)) throw UsageError("poll_s", "must be positive");
  if (!(config.stop_grace_s >= 0.0)) throw UsageError("stop_grace_s", "must not be negative");
}

std::vector<JobOutcome> RunJobs(const std::vector<Job>& jobs, const JobRunnerConfig& config,
                                const std::function<void(int done, int failed)>& on_poll) {
  Validate(config);
  std::vector<JobOutcome> outcomes(jobs.size());
  RunningSet set(config.stop_grace_s);
  std::vector<Running>& running = set.items();
  size_t next = 0;
  int done = 0, failed = 0;
  const auto finish = [&](size_t job, const ChildExit& exit, double wall_s) {
    JobOutcome& o = outcomes[job];
    o.exit = exit;
    o.wall_s = wall_s;
    if (!exit.ok()) o.error = ChildError(exit, jobs[job].log_path);
    ++done;
    failed += exit.ok() ? 0 : 1;
  };
  while (next < jobs.size() || !running.empty()) {
    // Start jobs while there is room.
    while (next < jobs.size() && static_cast<int>(running.size()) < config.parallel) {
      const size_t job = next++;
      try {
        running.push_back({job, std::make_unique<ChildProcess>(jobs[job].program, jobs[job].argv, jobs[job].log_path), Stopwatch()});
      } catch (const Error& e) {
        outcomes[job].exit = ChildExit{127, 0};
        outcomes[job].error = e.what();
        ++done;
        ++failed;
      }
    }
    // Reap the ones that ended.
    for (size_t i = 0; i < running.size();) {
      if (const auto exit = running[i].child->Poll()) {
        finish(running[i].job, *exit, running[i].clock.Lap() / 1000.0);
        running.erase(running.begin() + static_cast<std::ptrdiff_t>(i));
      } else {
        ++i;
      }
    }
    on_poll(done, failed);
    if (!running.empty()) std::this_thread::sleep_for(std::chrono::duration<double>(config.poll_s));
  }
  return outcomes;
}

}  // namespace semap
