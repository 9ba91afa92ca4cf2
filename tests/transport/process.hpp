#pragma once
// Starting the project's executables from tests: real processes, real sockets.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace amsys::test {

inline std::string bin(const std::string& name) {
  return std::string(AMSYS_BIN_DIR) + "/" + name;
}

// Whether FILE has a line containing TEXT (a missing file has none).
inline bool file_has_line(const std::string& file, const std::string& text) {
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);)
    if (line.find(text) != std::string::npos) return true;
  return false;
}

// Waits up to TIMEOUT_S seconds until FILE (a child's log, still being written) has such a line.
inline bool wait_for_line(const std::string& file, const std::string& text, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!file_has_line(file, text)) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return true;
}

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr together
};

// Runs a shell command to completion and captures its output.
inline CommandResult run(const std::string& command) {
  CommandResult r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe) != nullptr) r.out += buf.data();
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// Local and peer addresses of the UDP sockets of one process (in network namespace NS, when
// given), from `ss -uapn`.
inline std::vector<std::pair<std::string, std::string>> udp_sockets_of(pid_t pid,
                                                                       const std::string& ns = "") {
  const std::string prefix = ns.empty() ? "" : "ip netns exec " + ns + " ";
  const CommandResult r = run(prefix + "ss -uapnH");
  std::vector<std::pair<std::string, std::string>> out;
  std::istringstream in(r.out);
  const std::string tag = "pid=" + std::to_string(pid) + ",";
  for (std::string line; std::getline(in, line);) {
    if (line.find(tag) == std::string::npos) continue;
    std::istringstream fields(line);
    std::string state, recvq, sendq, local, peer;
    fields >> state >> recvq >> sendq >> local >> peer;
    out.emplace_back(local, peer);
  }
  return out;
}

// The UDP ports that process `pid` has bound.
inline std::set<int> udp_ports_of(pid_t pid) {
  std::set<int> ports;
  for (const auto& [local, peer] : udp_sockets_of(pid)) {
    const auto colon = local.rfind(':');
    if (colon != std::string::npos) ports.insert(std::stoi(local.substr(colon + 1)));
  }
  return ports;
}

// A child process that runs in the background; killed (SIGKILL) if still running at the end.
class Child {
 public:
  explicit Child(const std::vector<std::string>& argv, const std::string& out_file = "/dev/null") {
    pid_ = fork();
    if (pid_ == 0) {
      FILE* f = std::freopen(out_file.c_str(), "w", stdout);
      (void)f;
      dup2(fileno(stdout), fileno(stderr));
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execvp(args[0], args.data());
      _exit(127);
    }
  }
  ~Child() {
    if (pid_ > 0 && !done_) {
      ::kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  pid_t pid() const { return pid_; }
  // Once waited for, the pid may belong to another process: no signal goes to it then.
  void signal(int sig) {
    if (pid_ > 0 && !done_) ::kill(pid_, sig);
  }
  // The exit code (-1 if killed by a signal); waiting again returns the same.
  int wait() {
    if (done_ || pid_ <= 0) return exit_code_;
    int status = 0;
    waitpid(pid_, &status, 0);
    done_ = true;
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return exit_code_;
  }

 private:
  pid_t pid_ = -1;
  bool done_ = false;
  int exit_code_ = -1;
};

}  // namespace amsys::test
