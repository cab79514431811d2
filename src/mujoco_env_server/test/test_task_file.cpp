// Task files (task_file.hpp): built-in tasks written as task files step bit for bit like the
// built-in ones; the example robot loads and runs; and each class of bad file stops the load
// with a message that names the key and its line.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "mujoco_env_server/env_slot.hpp"
#include "mujoco_env_server/task_file.hpp"

using namespace cemsac::env;
using cemsac::Rng;

namespace {

const std::string kTestDir = MUJOCO_ENV_TEST_DIR;
const std::string kModelDir = MUJOCO_ENV_MODEL_DIR;

bool bitEqual(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// One step of a trajectory: everything a client sees.
struct Record {
  std::vector<double> obs, info;
  double reward;
  bool terminated, truncated;
};

// Episodes of random actions (uniform in the box) from one seed, 300 steps in all.
std::vector<Record> trajectory(const LoadedTask& task, ContactForces contacts, uint64_t seed, int steps = 300) {
  EnvSlot e(task, {contacts}, seed);
  Rng rng(seed + 1000);
  std::vector<Record> out;
  std::vector<double> obs(e.observationDim()), info(e.infoDim()), a(e.actionDim());
  e.reset(obs.data());
  out.push_back({obs, {}, 0.0, false, false});
  for (int k = 0; k < steps; ++k) {
    for (int i = 0; i < e.actionDim(); ++i) a[i] = rng.uniform(e.actionLow()[i], e.actionHigh()[i]);
    const StepResult r = e.step(a.data(), obs.data(), info.data());
    out.push_back({obs, info, r.reward, r.terminated, r.truncated});
    if (r.end != EpisodeEnd::kNone) {
      e.reset(obs.data());
      out.push_back({obs, {}, 0.0, false, false});
    }
  }
  return out;
}

// Compares two trajectories bit for bit; returns the number of differing records.
int differences(const std::vector<Record>& a, const std::vector<Record>& b) {
  if (a.size() != b.size()) return 1 << 20;
  int n = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const bool same = bitEqual(a[i].obs, b[i].obs) && bitEqual(a[i].info, b[i].info) &&
                      std::memcmp(&a[i].reward, &b[i].reward, sizeof(double)) == 0 &&
                      a[i].terminated == b[i].terminated && a[i].truncated == b[i].truncated;
    n += !same;
  }
  return n;
}

struct Reproduction {
  const char* builtin;
  const char* file;
  ContactForces contacts;
};

class TaskFileReproduces : public ::testing::TestWithParam<Reproduction> {};

// A scratch directory for generated task files, removed at the end.
class ScratchDir {
 public:
  ScratchDir() {
    char tmpl[] = "/tmp/test_task_file_XXXXXX";
    dir_ = mkdtemp(tmpl);
  }
  ~ScratchDir() {
    for (const auto& f : files_) std::remove(f.c_str());
    rmdir(dir_.c_str());
  }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    files_.push_back(path);
    return path;
  }

 private:
  std::string dir_;
  std::vector<std::string> files_;
};

// The loader's message for a file, or "" when it loads.
std::string loadError(const std::string& path) {
  try {
    loadTaskFile(path);
  } catch (const TaskFileError& e) {
    return e.what();
  }
  return "";
}

// A valid task file over the project's hopper.xml, with `extra` appended (YAML lines).
std::string hopperFile(const std::string& reward_lines, const std::string& extra = "") {
  return "model: " + kModelDir + "/hopper.xml\n" + "frame_skip: 4\n" + "reward:\n" + reward_lines + extra;
}

}  // namespace

TEST_P(TaskFileReproduces, TheBuiltinTaskBitForBit) {
  const Reproduction& p = GetParam();
  const LoadedTask builtin = loadTask(p.builtin);
  const LoadedTask file = loadTask(kTestDir + "/task_files/" + p.file);
  // the same spec and info keys
  EXPECT_EQ(file.task->observationDim(), builtin.task->observationDim());
  EXPECT_EQ(file.task->spec().frame_skip, builtin.task->spec().frame_skip);
  EXPECT_EQ(file.task->spec().max_episode_steps, builtin.task->spec().max_episode_steps);
  EXPECT_EQ(file.task->spec().reset_noise, builtin.task->spec().reset_noise);
  EXPECT_EQ(file.task->spec().reset_noise_scale, builtin.task->spec().reset_noise_scale);
  EXPECT_EQ(file.task->infoKeys(), builtin.task->infoKeys());
  int terminations = 0;
  for (uint64_t seed : {0, 1, 2}) {
    const auto a = trajectory(builtin, p.contacts, seed), b = trajectory(file, p.contacts, seed);
    EXPECT_EQ(differences(a, b), 0) << p.file << " seed " << seed;
    for (const auto& r : a) terminations += r.terminated;
  }
  // the trajectories cross the health check, so termination is compared too
  if (std::string(p.builtin) != "Ant-v3") {
    EXPECT_GT(terminations, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Builtins, TaskFileReproduces,
                         ::testing::Values(Reproduction{"Hopper-v3", "hopper.yaml", ContactForces::kBenchmark},
                                           Reproduction{"Walker2d-v3", "walker2d.yaml", ContactForces::kBenchmark},
                                           Reproduction{"Ant-v3", "ant.yaml", ContactForces::kComputed}),
                         [](const auto& info) {
                           return std::string(info.param.file).substr(0, std::string(info.param.file).find('.'));
                         });

// The comparison can fail: one weight off in the 4th digit changes the rewards.
TEST(TaskFile, ReproductionTestDetectsAChangedWeight) {
  ScratchDir dir;
  std::ifstream in(kTestDir + "/task_files/hopper.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = text.find("weight: 1.0e-3");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, std::strlen("weight: 1.0e-3"), "weight: 1.001e-3");
  text.replace(text.find("../../models/hopper.xml"), std::strlen("../../models/hopper.xml"), kModelDir + "/hopper.xml");
  const LoadedTask changed = loadTaskFile(dir.write("hopper_changed.yaml", text));
  EXPECT_GT(differences(trajectory(loadTask("Hopper-v3"), ContactForces::kBenchmark, 0),
                        trajectory(changed, ContactForces::kBenchmark, 0)),
            0);
}

// position: com with body: world is Humanoid-v3's mass centre, bit for bit (its observation is
// beyond the vocabulary, so the trajectories cannot be compared whole)
TEST(TaskFile, ComOfTheWorldIsHumanoidsMassCentre) {
  ScratchDir dir;
  const LoadedTask file = loadTaskFile(dir.write(
      "h.yaml",
      "model: " + kModelDir + "/humanoid.xml\nreward:\n  forward: {body: world, position: com, weight: 1.25}\n"));
  const LoadedTask builtin = loadTask("Humanoid-v3");
  const mjModel* m = builtin.model.get();
  DataPtr d = makeData(m);
  Rng rng(5);
  for (int k = 0; k < 20; ++k) {
    mj_resetData(m, d.get());
    for (int i = 0; i < m->nq; ++i) d->qpos[i] += rng.uniform(-0.3, 0.3);
    mj_forward(m, d.get());
    const double a = builtin.task->trackedPosition(m, d.get()), b = file.task->trackedPosition(m, d.get());
    EXPECT_EQ(std::memcmp(&a, &b, sizeof(double)), 0) << a << " " << b;
  }
  // a subtree's mass centre is its own: a thigh's is not the whole model's
  const LoadedTask thigh = loadTaskFile(dir.write(
      "t.yaml", "model: " + kModelDir + "/humanoid.xml\nreward:\n  forward: {body: right_thigh, position: com}\n"));
  EXPECT_NE(thigh.task->trackedPosition(m, d.get()), builtin.task->trackedPosition(m, d.get()));
}

// Defaults: the id is the file name, the info keys follow the components present.
TEST(TaskFile, DefaultsAndInfoKeys) {
  ScratchDir dir;
  const LoadedTask t = loadTaskFile(dir.write("my_robot.yaml", hopperFile("  ctrl_cost: {weight: 0.1}\n")));
  EXPECT_EQ(t.task->spec().id, "my_robot");
  EXPECT_EQ(t.task->spec().max_episode_steps, 1000);
  EXPECT_EQ(t.task->observationDim(), 12);  // qpos (6) + qvel (6)
  EXPECT_EQ(t.task->infoKeys(), std::vector<std::string>{"reward_ctrl"});
  EXPECT_TRUE(isTaskFilePath("a/b.yaml"));
  EXPECT_TRUE(isTaskFilePath("b.yml"));
  EXPECT_FALSE(isTaskFilePath("Hopper-v3"));
}

// The example robot of models/examples/ loads from its task file and drives: full torque on both
// wheels earns far more than random torques (the gap the CI learning test relies on), and it
// neither diverges nor tips over doing it.
TEST(TaskFile, TheExampleRobotDrivesForward) {
  const LoadedTask t = loadTask(kModelDir + "/examples/wheeled_cart.yaml");
  EXPECT_EQ(t.task->spec().id, "WheeledCart-v0");
  EXPECT_EQ(t.task->observationDim(), 9);
  EXPECT_EQ(t.model->nu, 2);
  const std::vector<std::string> keys = {"reward_forward", "reward_ctrl", "reward_survive", "x_position", "x_velocity"};
  EXPECT_EQ(t.task->infoKeys(), keys);
  auto episode = [&](bool random, uint64_t seed, StepResult* last) {
    EnvSlot e(t, {}, seed);
    Rng rng(seed);
    std::vector<double> obs(e.observationDim()), info(e.infoDim()), a(e.actionDim(), 1.0);
    e.reset(obs.data());
    StepResult r;
    do {
      if (random)
        for (auto& x : a) x = rng.uniform(-1.0, 1.0);
      r = e.step(a.data(), obs.data(), info.data());
    } while (r.end == EpisodeEnd::kNone);
    *last = r;
    return e.episodeReturn();
  };
  StepResult end;
  double random_return = 0.0;
  for (uint64_t s = 0; s < 5; ++s) {
    random_return += episode(true, s, &end) / 5;
    EXPECT_NE(end.end, EpisodeEnd::kDiverged);
  }
  const double full = episode(false, 0, &end);
  EXPECT_EQ(end.end, EpisodeEnd::kTimeLimit);
  EXPECT_EQ(end.episode_step, 250);
  std::printf("WheeledCart-v0: full torque %.1f, random torques %.1f (mean of 5)\n", full, random_return);
  EXPECT_GT(full, random_return + 200.0);
}

// ---------------------------------------------------------------------------------------------
// one test per class of bad file: each message names the key and the line and says what to do

TEST(TaskFileErrors, UnknownKeyIsNamedWithItsLineAndTheNearestValidKey) {
  ScratchDir dir;
  const std::string msg = loadError(dir.write(
      "t.yaml", hopperFile("  ctrl_cost: {weight: 0.1}\n  healthy:\n    body: torso\n    z_rnage: [0.7, 2]\n")));
  EXPECT_NE(msg.find("line 7"), std::string::npos) << msg;
  EXPECT_NE(msg.find("reward.healthy.z_rnage: unknown key"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean reward.healthy.z_range?"), std::string::npos) << msg;
  // at the top level too
  const std::string top = loadError(dir.write("u.yaml", hopperFile("  ctrl_cost: {weight: 0.1}\n", "frameskip: 4\n")));
  EXPECT_NE(top.find("line 5: frameskip: unknown key (did you mean frame_skip?)"), std::string::npos) << top;
}

TEST(TaskFileErrors, BodyTheModelLacksIsNamedWithTheModelsBodies) {
  ScratchDir dir;
  const std::string msg = loadError(dir.write("t.yaml", hopperFile("  forward: {body: pelvis}\n")));
  EXPECT_NE(msg.find("line 4: reward.forward.body: the model"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no body named 'pelvis'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("torso"), std::string::npos) << msg;
  // a body of the wrong kind for what is read: the thigh has no slide joint along x
  const std::string kind = loadError(dir.write("k.yaml", hopperFile("  forward: {body: thigh}\n")));
  EXPECT_NE(kind.find("has no free joint and no slide joint along x"), std::string::npos) << kind;
  EXPECT_NE(kind.find("position: frame"), std::string::npos) << kind;
}

TEST(TaskFileErrors, BadRangeIsNamedWithItsLine) {
  ScratchDir dir;
  const std::string msg =
      loadError(dir.write("t.yaml", hopperFile("  healthy:\n    body: torso\n    angle_range: [0.2, -0.2]\n")));
  EXPECT_NE(msg.find("line 6: reward.healthy.angle_range: is the range [0.2, -0.2] but must have lo < hi"),
            std::string::npos)
      << msg;
  const std::string shape = loadError(dir.write("s.yaml", hopperFile("  healthy: {body: torso, z_range: [0.7]}\n")));
  EXPECT_NE(shape.find("reward.healthy.z_range: must be a range [lo, hi]"), std::string::npos) << shape;
}

TEST(TaskFileErrors, ModelThatDoesNotCompileGivesMujocosMessage) {
  ScratchDir dir;
  const std::string model =
      dir.write("broken.xml", "<mujoco>\n  <worldbody>\n    <bodyy/>\n  </worldbody>\n</mujoco>\n");
  const std::string msg = loadError(dir.write("t.yaml", "model: broken.xml\nreward:\n  ctrl_cost: {weight: 0.1}\n"));
  EXPECT_NE(msg.find("line 1: model: cannot compile model"), std::string::npos) << msg;
  // MuJoCo's own words, with the XML line
  EXPECT_NE(msg.find("bodyy"), std::string::npos) << msg;
  EXPECT_NE(msg.find("line 3"), std::string::npos) << msg;
  // a model path that does not exist, relative to the task file
  const std::string missing = loadError(dir.write("m.yaml", "model: nowhere.xml\nreward:\n  ctrl_cost: {weight: 1}\n"));
  EXPECT_NE(missing.find("model: model file not found"), std::string::npos) << missing;
}

TEST(TaskFileErrors, WrongTypesAndValuesAreNamed) {
  ScratchDir dir;
  const std::string type = loadError(dir.write(
      "t.yaml", "model: " + kModelDir + "/hopper.xml\nframe_skip: four\nreward:\n  ctrl_cost: {weight: 1}\n"));
  EXPECT_NE(type.find("line 2: frame_skip: must be an integer (got 'four')"), std::string::npos) << type;
  const std::string skip = loadError(
      dir.write("s.yaml", "model: " + kModelDir + "/hopper.xml\nframe_skip: 0\nreward:\n  ctrl_cost: {weight: 1}\n"));
  EXPECT_NE(skip.find("line 2: frame_skip: is 0 but must be >= 1"), std::string::npos) << skip;
  const std::string noise = loadError(dir.write(
      "n.yaml", hopperFile("  ctrl_cost: {weight: 1}\n", "reset_noise: {distribution: gaussian, scale: 0.1}\n")));
  EXPECT_NE(noise.find("reset_noise.distribution: must be uniform"), std::string::npos) << noise;
  const std::string none = loadError(dir.write("r.yaml", hopperFile("  {}\n")));
  EXPECT_NE(none.find("reward: names no component"), std::string::npos) << none;
  const std::string qpos =
      loadError(dir.write("q.yaml", hopperFile("  ctrl_cost: {weight: 1}\n", "observation: {qpos_skip: 7}\n")));
  EXPECT_NE(qpos.find("observation.qpos_skip: is 7 but the model has only nq = 6"), std::string::npos) << qpos;
}

TEST(TaskFileErrors, KeysWrittenTwiceOrWithoutTheirRangeAreNamed) {
  ScratchDir dir;
  const std::string twice = loadError(dir.write("t.yaml", hopperFile("  ctrl_cost: {weight: 1}\n", "frame_skip: 5\n")));
  EXPECT_NE(twice.find("frame_skip: appears twice (the second at line 5)"), std::string::npos) << twice;
  const std::string skip = loadError(dir.write("s.yaml", hopperFile("  healthy: {body: torso, state_skip: 2}\n")));
  EXPECT_NE(skip.find("reward.healthy.state_skip: is set but state_range is not"), std::string::npos) << skip;
}

TEST(TaskFileErrors, SyntaxErrorAndMissingFile) {
  ScratchDir dir;
  const std::string syntax = loadError(dir.write("t.yaml", "model: a.xml\nreward: [1, 2\n"));
  EXPECT_NE(syntax.find("not valid YAML"), std::string::npos) << syntax;
  EXPECT_NE(loadError("/nonexistent/robot.yaml").find("not found"), std::string::npos);
}
