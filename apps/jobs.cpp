/// @file jobs.cpp
/// Child processes of gbm (see jobs.hpp).

#include "apps/jobs.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <map>
#include <stdexcept>

#include <fmt/format.h>

extern char** environ;

namespace gbm::apps {

pid_t spawn(const std::string& exe, const std::vector<std::string>& args,
            const std::filesystem::path& log, bool append) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(),
                                   O_WRONLY | O_CREAT | (append ? O_APPEND : O_TRUNC), 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> argv;
  std::vector<std::string> words{exe};
  words.insert(words.end(), args.begin(), args.end());
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error(fmt::format("cannot start {}: error {}", exe, rc));
  return pid;
}

int wait_for(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("waiting for a child process failed");
  }
  return status;
}

std::string status_text(int status) {
  return WIFEXITED(status) ? fmt::format("exit {}", WEXITSTATUS(status))
                           : fmt::format("signal {}", WTERMSIG(status));
}

bool succeeded(int status) {
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

void run_jobs(const std::string& exe, const std::vector<RunJob>& jobs, int threads,
              const std::function<void(std::size_t, int, double)>& done) {
  using clock = std::chrono::steady_clock;
  struct Running {
    std::size_t index;
    int threads;
    clock::time_point start;
  };
  std::map<pid_t, Running> running;
  std::size_t next = 0;
  int busy = 0;
  while (next < jobs.size() || !running.empty()) {
    // Start what fits; the first job always starts when nothing runs.
    while (next < jobs.size() && (running.empty() || busy + jobs[next].threads <= threads)) {
      const RunJob& j = jobs[next];
      std::vector<std::string> args =
          j.resume ? std::vector<std::string>{"run", "--resume", j.folder.string()}
                   : std::vector<std::string>{"run", (j.folder / "scene.toml").string(), "--out",
                                              j.folder.string()};
      args.insert(args.end(), {"--threads", std::to_string(j.threads)});
      args.insert(args.end(), j.extra.begin(), j.extra.end());
      const pid_t pid = spawn(exe, args, j.folder / "run.log", j.resume);
      running[pid] = {next, j.threads, clock::now()};
      busy += j.threads;
      ++next;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error("waiting for a run failed");
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const Running r = it->second;
    running.erase(it);
    busy -= r.threads;
    done(r.index, status, std::chrono::duration<double>(clock::now() - r.start).count());
  }
}

}  // namespace gbm::apps
