// Helpers for the benchmark commands (bench_env, bench_train): child processes that are stopped
// when they go out of scope, a ROS master of their own when none runs, and the directory of the
// running executable (where its sibling executables live in the devel space).
#pragma once

#include <fcntl.h>
#include <netdb.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace cemsac::bench {

// A child process (rosmaster, env_server) stopped with SIGINT, then SIGKILL, on destruction.
class Child {
 public:
  // quiet: the child's stdout and stderr go to /dev/null, so the figures stay readable
  explicit Child(const std::vector<std::string>& argv, bool quiet = true) {
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    if (quiet) {
      posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
      posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    }
    const int rc = posix_spawnp(&pid_, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) throw std::runtime_error("cannot start " + argv[0]);
  }
  ~Child() {
    if (pid_ <= 0) return;
    kill(pid_, SIGINT);
    for (int i = 0; i < 50; ++i) {
      if (waitpid(pid_, nullptr, WNOHANG) == pid_) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

 private:
  pid_t pid_ = -1;
};

// Whether something listens at the host:port of a master URI (before ros::init, which can
// only run once).
inline bool masterReachable(const std::string& uri) {
  std::string rest = uri.substr(uri.find("://") == std::string::npos ? 0 : uri.find("://") + 3);
  const size_t colon = rest.find(':');
  if (colon == std::string::npos) return false;
  const std::string host = rest.substr(0, colon);
  const std::string port = rest.substr(colon + 1, rest.find('/', colon) - colon - 1);
  addrinfo hints{}, *res = nullptr;
  hints.ai_socktype = SOCK_STREAM;
  if (getaddrinfo(host.c_str(), port.c_str(), &hints, &res) != 0) return false;
  bool ok = false;
  for (addrinfo* p = res; p && !ok; p = p->ai_next) {
    const int fd = socket(p->ai_family, p->ai_socktype, p->ai_protocol);
    if (fd < 0) continue;
    ok = connect(fd, p->ai_addr, p->ai_addrlen) == 0;
    close(fd);
  }
  freeaddrinfo(res);
  return ok;
}

// If no ROS master answers at $ROS_MASTER_URI, starts one (rosmaster --core) on a port derived
// from the pid and points ROS_MASTER_URI at it; call before ros::init. Returns the master child
// (or nullptr when one was already running).
inline std::unique_ptr<Child> ensureMaster(const char* who) {
  const char* uri = std::getenv("ROS_MASTER_URI");
  if (uri && masterReachable(uri)) return nullptr;
  const int port = 20000 + getpid() % 20000;
  const std::string master_uri = "http://localhost:" + std::to_string(port);
  setenv("ROS_MASTER_URI", master_uri.c_str(), 1);
  if (!std::getenv("ROS_HOSTNAME") && !std::getenv("ROS_IP")) setenv("ROS_HOSTNAME", "localhost", 1);
  auto master = std::make_unique<Child>(std::vector<std::string>{"rosmaster", "--core", "-p", std::to_string(port)});
  std::fprintf(stderr, "%s: no ROS master running; started one at %s\n", who, master_uri.c_str());
  return master;
}

inline std::string selfDir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return ".";
  buf[n] = 0;
  std::string p(buf);
  return p.substr(0, p.rfind('/'));
}

}  // namespace cemsac::bench
