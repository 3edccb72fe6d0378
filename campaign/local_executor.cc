#include "campaign/local_executor.h"

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <fmt/format.h>
#include <fstream>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "campaign/text_file.h"

namespace flowarrest {

namespace fs = std::filesystem;

namespace {

RunCompletion completion_of(const RunTask& task, int wait_status, const fs::path& log) {
  RunCompletion c{task.run_id, task.hash, RunCompletion::Kind::kCrashed, ""};
  if (WIFEXITED(wait_status)) {
    switch (WEXITSTATUS(wait_status)) {
      case 0:
        c.kind = RunCompletion::Kind::kFinished;
        return c;
      case 1:
        c.kind = RunCompletion::Kind::kRunFailed;
        return c;
      case 3:
        c.kind = RunCompletion::Kind::kInterrupted;
        return c;
      case 4:
        c.kind = RunCompletion::Kind::kNoSpace;
        c.reason = fmt::format("no space left on device for the run's files (see {})", log.string());
        return c;
      default:
        c.reason = fmt::format("worker exited with status {} (see {})", WEXITSTATUS(wait_status), log.string());
        return c;
    }
  }
  if (WIFSIGNALED(wait_status)) {
    const int sig = WTERMSIG(wait_status);
    c.reason = fmt::format("worker killed by signal {} ({})", sig, strsignal(sig));
  }
  return c;
}

// In the child, between fork and exec: only async-signal-safe calls.
[[noreturn]] void exec_worker(const std::vector<std::string>& args, const fs::path& dir, int lock_fd,
                              pid_t manager) {
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (getppid() != manager) _exit(3);  // the manager died before prctl took effect
  // A process group of its own: Ctrl-C on a terminal signals the manager's group, and the
  // manager then stops each worker with one SIGTERM. A worker in that group too would get
  // two signals, and the second ends a run before its checkpoint is written.
  setpgid(0, 0);
  (void)lock_fd;                         // inherited: the lock lives as long as this process
  const std::string log = (dir / "log.txt").string();
  const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd >= 0) {
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
  }
  const int null = open("/dev/null", O_RDONLY);
  if (null >= 0) dup2(null, STDIN_FILENO);
  if (chdir(dir.c_str()) != 0) _exit(127);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  execv(argv[0], argv.data());
  _exit(127);
}

std::string host_name() {
  char name[256] = {};
  gethostname(name, sizeof(name) - 1);
  return name;
}

}  // namespace

bool Executor::has_result(const std::string& hash) const {
  return fs::exists(run_dir(hash) / "out" / "summary.json");
}

LocalExecutor::LocalExecutor(fs::path work_dir, std::string program, int workers)
    : Executor(std::move(work_dir)), program_(std::move(program)), workers_(std::max(1, workers)),
      host_(host_name()) {}

LocalExecutor::~LocalExecutor() { stop(); }

std::vector<StartedRun> LocalExecutor::start(const std::vector<RunTask>& queued) {
  std::vector<StartedRun> started;
  for (const RunTask& task : queued) {
    if (!has_free_slot()) break;
    if (const pid_t pid = start_one(task)) started.push_back({task.run_id, host_, pid});
  }
  return started;
}

pid_t LocalExecutor::start_one(const RunTask& task) {
  const fs::path dir = run_dir(task.hash);
  fs::create_directories(dir);
  const int lock_fd = open((dir / "lock").c_str(), O_RDWR | O_CREAT, 0644);
  if (lock_fd < 0) throw std::runtime_error(fmt::format("{}: cannot open: {}", (dir / "lock").string(), std::strerror(errno)));
  if (flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
    close(lock_fd);
    return 0;  // a worker of an earlier manager is still finishing this run
  }
  // Checked: a spec cut short by a full disk would fail the run as bad input.
  write_atomically((dir / "spec.json").string(), task.spec_json + "\n");
  std::vector<std::string> args{program_, "run"};
  if (fs::exists(dir / "out.partial" / "checkpoint.bin")) {
    args.insert(args.end(), {"--resume", "out"});
  } else {
    args.insert(args.end(), {"spec.json", "--out", "out", "--force"});
  }
  args.push_back("--quiet");
  const pid_t manager = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    close(lock_fd);
    throw std::runtime_error(fmt::format("fork failed: {}", std::strerror(errno)));
  }
  if (pid == 0) exec_worker(args, dir, lock_fd, manager);
  close(lock_fd);  // the child's copy keeps the lock
  children_[pid] = task;
  return pid;
}

std::vector<RunCompletion> LocalExecutor::wait(double timeout_seconds) {
  std::vector<RunCompletion> done;
  if (children_.empty()) {  // e.g. every queued run still locked by an earlier manager's worker
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(timeout_seconds, 0.2)));
    return done;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_seconds);
  while (!children_.empty()) {
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      auto it = children_.find(pid);
      if (it == children_.end()) continue;
      RunCompletion c = completion_of(it->second, status, run_dir(it->second.hash) / "log.txt");
      // Our own stop request reached a worker still starting, before its handler was set:
      // nothing was lost, so it is an interruption, not a crash.
      if (stopping_ && WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) {
        c.kind = RunCompletion::Kind::kInterrupted;
        c.reason = "interrupted: stopped while starting; restarts from its last checkpoint";
      }
      done.push_back(std::move(c));
      children_.erase(it);
      continue;
    }
    if (!done.empty() || std::chrono::steady_clock::now() >= deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return done;
}

std::vector<RunCompletion> LocalExecutor::stop() {
  stopping_ = true;
  for (const auto& [pid, task] : children_) kill(pid, SIGTERM);
  std::vector<RunCompletion> done;
  while (!children_.empty()) {
    auto some = wait(1.0);
    done.insert(done.end(), some.begin(), some.end());
  }
  return done;
}

}  // namespace flowarrest
