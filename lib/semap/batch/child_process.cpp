#include "semap/batch/child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <thread>

#include "semap/base/error.hpp"
#include "semap/base/text.hpp"

extern char** environ;

namespace semap {

namespace {

ChildExit ExitOf(int status) {
  ChildExit e;
  if (WIFSIGNALED(status)) e.signal = WTERMSIG(status);
  if (WIFEXITED(status)) e.exit_code = WEXITSTATUS(status);
  return e;
}

/// posix_spawn's file actions, freed on every path.
struct FileActions {
  posix_spawn_file_actions_t actions;
  FileActions() { posix_spawn_file_actions_init(&actions); }
  ~FileActions() { posix_spawn_file_actions_destroy(&actions); }
};

}  // namespace

ChildProcess::ChildProcess(const std::string& program, const std::vector<std::string>& argv,
                           const std::string& log_path) {
  if (argv.empty()) throw Error("no arguments for " + program);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  FileActions files;
  posix_spawn_file_actions_addopen(&files.actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  if (!log_path.empty()) {
    posix_spawn_file_actions_addopen(&files.actions, STDOUT_FILENO, log_path.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&files.actions, STDOUT_FILENO, STDERR_FILENO);
  }
  const int rc = posix_spawn(&pid_, program.c_str(), &files.actions, nullptr, args.data(), environ);
  if (rc != 0) throw Error("cannot start " + argv[0] + ": " + std::strerror(rc));
}

ChildProcess::~ChildProcess() {
  if (exit_) return;
  Signal(SIGTERM);
  Wait(10.0);
}

std::optional<ChildExit> ChildProcess::Poll() {
  if (exit_) return exit_;
  int status = 0;
  const pid_t r = ::waitpid(pid_, &status, WNOHANG);
  if (r == pid_) exit_ = ExitOf(status);
  if (r < 0 && errno != EINTR) exit_ = ChildExit{127, 0};  // not our child any more
  return exit_;
}

void ChildProcess::Signal(int signal) {
  if (!Poll()) ::kill(pid_, signal);
}

ChildExit ChildProcess::Wait(double grace_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_s);
  bool killed = false;
  while (!Poll()) {
    if (!killed && std::chrono::steady_clock::now() > deadline) {
      ::kill(pid_, SIGKILL);
      killed = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return *exit_;
}

std::string ChildError(const ChildExit& exit, const std::string& log_path) {
  constexpr std::streamoff kTailBytes = 65536;
  std::string tail;
  if (std::ifstream in{log_path, std::ios::binary}) {
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    in.seekg(size > kTailBytes ? size - kTailBytes : 0);
    tail.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::string last, last_semap;
  size_t start = 0;
  while (start < tail.size()) {
    size_t end = tail.find('\n', start);
    if (end == std::string::npos) end = tail.size();
    // A progress line redrawn with '\r': its last drawing.
    std::string line = tail.substr(start, end - start);
    if (const size_t cr = line.find_last_of('\r'); cr != std::string::npos) line = line.substr(cr + 1);
    line = Trim(line);
    if (!line.empty()) last = line;
    if (line.rfind("semap: ", 0) == 0 && line.rfind("semap: note: ", 0) != 0) last_semap = line.substr(7);
    start = end + 1;
  }
  const std::string message = !last_semap.empty() ? last_semap : last;
  const std::string how = exit.signal != 0 ? "killed by signal " + std::to_string(exit.signal)
                                           : "exit code " + std::to_string(exit.exit_code);
  return message.empty() ? how : Excerpt(message, 300) + " (" + how + ")";
}

}  // namespace semap
