#include "cemsac_common/in_process.hpp"

#include <algorithm>
#include <map>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace cemsac::common::in_process {
namespace {

struct Entry {
  std::string kind;
  std::weak_ptr<void> server;
};

struct Registry {
  std::mutex mutex;
  std::map<std::string, Entry> servers;
  std::vector<std::atomic<bool>*> trainers;
  int ended = 0;
  int status = 0;
  bool exit_requested = false;
};

Registry& registry() {
  static Registry r;  // one per process: this function is defined in this shared library only
  return r;
}

}  // namespace

void publishServer(const std::string& name, const char* kind, const std::shared_ptr<void>& server) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  auto it = r.servers.find(name);
  if (it != r.servers.end() && !it->second.server.expired()) {
    throw std::invalid_argument("an env server named " + name +
                                " is already loaded in this process: give the second one another name");
  }
  r.servers[name] = Entry{kind, server};
}

void withdrawServer(const std::string& name, const void* server) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  auto it = r.servers.find(name);
  if (it == r.servers.end()) return;
  const std::shared_ptr<void> held = it->second.server.lock();
  if (!held || held.get() == server) r.servers.erase(it);
}

std::shared_ptr<void> findServer(const std::string& name, const char* kind) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  auto it = r.servers.find(name);
  if (it == r.servers.end() || it->second.kind != kind) return nullptr;
  return it->second.server.lock();
}

void enrolRun(std::atomic<bool>* stop) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.trainers.push_back(stop);
}

void runEnded(std::atomic<bool>* stop, int exit_status) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.trainers.erase(std::remove(r.trainers.begin(), r.trainers.end(), stop), r.trainers.end());
  ++r.ended;
  if (r.status == 0) r.status = exit_status;
}

void stopRuns() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (std::atomic<bool>* stop : r.trainers) stop->store(true);
}

int runningRuns() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  return static_cast<int>(r.trainers.size());
}

int endedRuns() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  return r.ended;
}

int exitStatus() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  return r.status;
}

void requestExit(int exit_status) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.exit_requested = true;
  if (r.status == 0) r.status = exit_status;
}

bool exitRequested() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  return r.exit_requested;
}

}  // namespace cemsac::common::in_process
