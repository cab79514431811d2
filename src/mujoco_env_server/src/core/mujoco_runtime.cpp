#include "mujoco_env_server/mujoco_runtime.hpp"

#include <sys/stat.h>
#include <cstdio>
#include <cstdlib>
#include <mutex>

#ifndef MUJOCO_ENV_MODEL_DIR
#define MUJOCO_ENV_MODEL_DIR "models"
#endif

namespace cemsac::env {
namespace {

std::mutex g_sink_mutex;
WarningSink g_sink;  // guarded by g_sink_mutex

// mju_error must not return: MuJoCo's callers assume it does not. Throwing unwinds through
// MuJoCo's C frames back to the caller of mj_step/mj_loadXML.
void throwingErrorHandler(const char* msg) { throw MujocoError(std::string("MuJoCo error: ") + msg); }

void forwardingWarningHandler(const char* msg) {
  std::string text = std::string("MuJoCo warning: ") + msg;
  std::unique_lock<std::mutex> lock(g_sink_mutex, std::try_to_lock);
  // never block inside the simulator: if another thread is reporting, print directly
  if (lock.owns_lock() && g_sink) {
    g_sink(text);
  } else {
    std::fprintf(stderr, "%s\n", text.c_str());
  }
}

std::string versionText(int v) {
  return std::to_string(v / 100) + "." + std::to_string((v / 10) % 10) + "." + std::to_string(v % 10);
}

}  // namespace

void ensureMujocoRuntime() {
  static std::once_flag once;
  static std::string version_error;
  std::call_once(once, [] {
    // the shared library must be the one the headers describe: struct layouts depend on it
    if (mj_version() != mjVERSION_HEADER) {
      version_error = "MuJoCo version mismatch: compiled against " + versionText(mjVERSION_HEADER) +
                      " but the loaded library is " + versionText(mj_version()) +
                      "; rebuild the workspace against the installed libmujoco-dev";
      return;
    }
    mju_user_error = throwingErrorHandler;
    mju_user_warning = forwardingWarningHandler;
  });
  if (!version_error.empty()) throw MujocoError(version_error);
}

void setWarningSink(WarningSink sink) {
  std::lock_guard<std::mutex> lock(g_sink_mutex);
  g_sink = std::move(sink);
}

std::string mujocoVersionString() { return versionText(mj_version()); }

ModelPtr loadModel(const std::string& path) {
  ensureMujocoRuntime();
  struct stat st;
  if (stat(path.c_str(), &st) != 0) {
    throw MujocoError("model file not found: " + path +
                      " (set CEMSAC_MODEL_DIR to the directory holding the project's models)");
  }
  char error[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  if (!m) throw MujocoError("cannot compile model " + path + ": " + error);
  return ModelPtr(m, ModelDeleter{});
}

DataPtr makeData(const mjModel* m) {
  ensureMujocoRuntime();
  mjData* d = mj_makeData(m);
  if (!d) throw MujocoError("mj_makeData failed (out of memory?)");
  return DataPtr(d);
}

std::string modelDirectory() {
  const char* env = std::getenv("CEMSAC_MODEL_DIR");
  if (env && *env) return env;
  return MUJOCO_ENV_MODEL_DIR;
}

}  // namespace cemsac::env
