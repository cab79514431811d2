// The MuJoCo boundary: version check, error and warning handlers, RAII ownership of
// mjModel/mjData, and where the project's model files live.
//
// MuJoCo 2.2's default error handler prints, waits for Enter and exits the process, which
// would take a ROS node down on a bad model path. ensureMujocoRuntime() replaces it with a
// handler that throws MujocoError (MuJoCo is built with unwind tables, and its own Python
// bindings rely on the same mechanism), and replaces the warning handler with one that
// forwards to a sink without blocking. Simulation warnings that matter for a step
// (mjWARN_BADQACC and friends) are read from mjData's counters by the env, not from here.
#pragma once

#include <mujoco/mujoco.h>

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

namespace cemsac::env {

// An error raised by MuJoCo itself (through mju_error) or at the boundary (load failures).
class MujocoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Checks that the MuJoCo library matches the headers the project was compiled against and
// installs the error/warning handlers. Idempotent and thread-safe; every entry point of the
// core (loadModel, EnvSlot) calls it. Throws MujocoError on a version mismatch.
void ensureMujocoRuntime();

// Where MuJoCo warnings (mju_warning) go: a sink that must not block (called from any
// thread, possibly from inside mj_step). The default prints to stderr. Pass nullptr to restore
// the default.
using WarningSink = std::function<void(const std::string& message)>;
void setWarningSink(WarningSink sink);

// The version the code was compiled against and the one loaded at run time, e.g. "2.2.2".
std::string mujocoVersionString();

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

// A compiled model is immutable once loaded and shared by every env slot.
using ModelPtr = std::shared_ptr<const mjModel>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// Compiles an MJCF file. Throws MujocoError naming the file and MuJoCo's message.
ModelPtr loadModel(const std::string& path);

// A fresh mjData for a model (all memory allocated here, none inside mj_step).
DataPtr makeData(const mjModel* m);

// The directory of the project's models: $CEMSAC_MODEL_DIR if set, else the package's
// models/ directory as configured at build time.
std::string modelDirectory();

}  // namespace cemsac::env
