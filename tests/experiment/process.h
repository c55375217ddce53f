#pragma once
// Running plm-experiment (or Xvfb) from a test as a user would: a child
// process with its own environment and resource limits, stdout and stderr to
// files, and polling for a condition instead of sleeping a fixed time.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "temp_dir.h"

extern char** environ;

namespace proc {

struct Options {
  std::vector<std::pair<std::string, std::string>> set_env;  // NAME, value
  std::vector<std::string> unset_env;                        // NAMEs
  long long file_size_limit = -1;  // RLIMIT_FSIZE in bytes (a "full disk"); -1 = none
  int stdout_fd = -1;              // >= 0: inherit this descriptor as stdout instead of the file
};

// The environment of this process with the changes of `o`.
inline std::vector<std::string> environment(const Options& o) {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) {
    const std::string kv = *e;
    const std::string name = kv.substr(0, kv.find('='));
    bool drop = false;
    for (const auto& u : o.unset_env) drop = drop || u == name;
    for (const auto& s : o.set_env) drop = drop || s.first == name;
    if (!drop) env.push_back(kv);
  }
  for (const auto& s : o.set_env) env.push_back(s.first + "=" + s.second);
  return env;
}

// Starts `exe args...` with stdout/stderr to the files; returns its pid (or -1).
inline pid_t spawn(const std::string& exe, const std::vector<std::string>& args, const std::string& out,
                   const std::string& err, const Options& o = {}) {
  std::vector<std::string> all = {exe};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env = environment(o);
  std::vector<char*> envp;
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  const pid_t pid = fork();
  if (pid != 0) return pid;
  // Child: async-signal-safe calls only.
  const int fo = o.stdout_fd >= 0 ? o.stdout_fd : open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int fe = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fo < 0 || fe < 0) _exit(126);
  dup2(fo, 1);
  dup2(fe, 2);
  if (o.file_size_limit >= 0) {
    rlimit r{rlim_t(o.file_size_limit), rlim_t(o.file_size_limit)};
    setrlimit(RLIMIT_FSIZE, &r);
    signal(SIGXFSZ, SIG_IGN);  // a write beyond the limit fails with EFBIG, as on a full disk
  }
  execve(exe.c_str(), argv.data(), envp.data());
  _exit(127);
}

// Exit code, or 128 + signal number when killed by a signal.
inline int wait_exit(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Polls `done` every 20 ms until it holds or `seconds` pass; returns whether it held.
template <class F>
bool poll_until(F&& done, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

// An X server of the test's own: Xvfb picks a free display and reports it
// (-displayfd). No window manager: keys go to the window under the pointer.
struct Xvfb {
  pid_t pid = -1;
  std::string display;
  // Starts it with its output in `dir`; false when Xvfb is missing or fails.
  bool start(const std::string& dir, const std::string& screen = "1024x768x24") {
    const std::string exe = plm_test::find_in_path("Xvfb");
    int fds[2];
    if (exe.empty() || pipe(fds) != 0) return false;
    pid = spawn(exe, {"-displayfd", std::to_string(fds[1]), "-screen", "0", screen, "-nolisten", "tcp"},
                dir + "/xvfb.out", dir + "/xvfb.err");
    close(fds[1]);
    std::string number;
    char c;
    pollfd p{fds[0], POLLIN, 0};
    // Xvfb writes the number once it accepts connections (EOF if it fails).
    while (poll(&p, 1, 60000) > 0 && read(fds[0], &c, 1) == 1 && c != '\n') number += c;
    close(fds[0]);
    display = ":" + number;
    return !number.empty();
  }
  // Kills the server at once, as a crashing display server goes.
  void kill_now() {
    if (pid <= 0) return;
    kill(pid, SIGKILL);
    wait_exit(pid);
    pid = -1;
  }
  ~Xvfb() { kill_now(); }
};

// Options that run a child on `x`'s display only.
inline Options on_display(const Xvfb& x) {
  Options o;
  o.set_env = {{"DISPLAY", x.display}};
  o.unset_env = {"WAYLAND_DISPLAY"};
  return o;
}

}  // namespace proc
