// render_policy: a video of a trained policy. Loads a run's checkpoint, plays the chosen policy
// for N deterministic episodes in the in-process MuJoCo task (the evaluation episodes of
// evaluate.launch, from the checkpoint's reset seeds), renders every
// K-th state with MuJoCo's renderer off-screen (OSMesa: no display needed) from a tracking camera
// with the task, policy, episode, step and return drawn on the frames, and encodes them with
// ffmpeg (.mp4, .gif, or a .png frame strip).
//
//   rosrun cemsac_ros render_policy RUN.ckpt --env Hopper-v3 [--policy mean|elite|actor]
//       [--episodes N] -o run.mp4
//
// Exit codes: 0 written; 1 bad arguments, a checkpoint that does not fit, or a failed encode (the
// output file is then not created).
#include <csignal>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <mujoco_env_server/scene.hpp>

#include "../node/checkpoint_file.hpp"
#include "cemsac/algo/algorithm.hpp"
#include "cemsac/algo/trainer.hpp"
#include "cemsac/env/mujoco_env.hpp"
#include "render_common.hpp"
#include "video_writer.hpp"

namespace {

using namespace cemsac;

const char* kUsage =
    "usage: render_policy CHECKPOINT --env ENV -o OUTPUT [options]\n"
    "  CHECKPOINT          a run's .ckpt (beside its bag)\n"
    "  --env ENV           the task the checkpoint was trained on (Hopper-v3, ..., or its task file)   [required]\n"
    "  --policy P          mean (the CEM mean), elite (the last generation's best) or actor (the RL\n"
    "                      actor; SAC's only policy); default mean, or actor for SAC\n"
    "  --episodes N        deterministic episodes, one after the other (1)\n"
    "  --max-steps S       stop each episode after S steps (default: the task's limit)\n";

// The env the trainer plays its evaluation episodes in, drawing the states it passes through.
class RenderingEnv : public algo::Env {
 public:
  RenderingEnv(algo::MujocoEnv& inner, render::OffscreenRenderer& renderer, render::VideoWriter& video,
               const render::VideoOptions& o, const std::string& title, const std::string& label, int episodes,
               int max_steps)
      : inner_(inner),
        renderer_(renderer),
        video_(video),
        scene_(inner.pool().slot(0).model()),
        title_(title),
        label_(label),
        overlay_(o.overlay),
        spacing_(render::frameSpacing(o, inner.spec().dt)),
        episodes_(episodes),
        max_steps_(max_steps),
        rgb_(static_cast<size_t>(o.width) * o.height * 3) {
    spec_ = inner_.spec();
    if (max_steps_ > 0) spec_.max_episode_steps = std::min(spec_.max_episode_steps, max_steps_);
  }
  const algo::EnvSpec& spec() const override { return spec_; }
  void reset(int slot, uint64_t seed, double* obs) override {
    inner_.reset(slot, seed, obs);
    ++episode_;
    step_ = 0;
    ret_ = 0;
    draw(slot);
  }
  algo::StepOutcome step(int slot, const double* action, double* obs) override {
    algo::StepOutcome r = inner_.step(slot, action, obs);
    ++step_;
    ret_ += r.reward;
    if (max_steps_ > 0 && step_ >= max_steps_ && !r.terminated) r.truncated = true;
    if (render::frameDue(step_, spacing_, r.terminated || r.truncated)) draw(slot);
    if (r.terminated || r.truncated) {
      std::printf("episode %d: return %.3f, length %d, %s\n", episode_ - 1, ret_, step_,
                  r.terminated ? "terminated" : "truncated");
    }
    return r;
  }
  int spacing() const { return spacing_; }

 private:
  void draw(int slot) {
    scene_.applyQpos(inner_.pool().slot(slot).data()->qpos, /*for_rendering=*/true);
    std::string left, right;
    if (overlay_) {
      left = title_ + "\nepisode\nstep\nreturn";
      right = label_ + "\n" + std::to_string(episode_) + "/" + std::to_string(episodes_) + "\n" +
              std::to_string(step_) + "\n" + render::fmt("%.1f", ret_);
    }
    renderer_.render(scene_.data(), left, right, rgb_.data());
    video_.add(rgb_.data());
  }
  algo::MujocoEnv& inner_;
  render::OffscreenRenderer& renderer_;
  render::VideoWriter& video_;
  env::Scene scene_;
  algo::EnvSpec spec_;
  std::string title_, label_;
  bool overlay_;
  int spacing_, episodes_, max_steps_;
  int episode_ = 0, step_ = 0;
  double ret_ = 0;
  std::vector<uint8_t> rgb_;
};

int run(int argc, char** argv) {
  std::string checkpoint, env_id, which;
  int episodes = 1, max_steps = 0;
  render::VideoOptions o;
  const bool go = render::parseCommandLine(argc, argv, kUsage, "checkpoint", o, checkpoint,
                                           [&](const std::string& a, const render::OptionValue& value) {
                                             if (a == "--env")
                                               env_id = value();
                                             else if (a == "--policy")
                                               which = value();
                                             else if (a == "--episodes")
                                               episodes = render::toInt(a, value());
                                             else if (a == "--max-steps")
                                               max_steps = render::toInt(a, value());
                                             else
                                               return false;
                                             return true;
                                           });
  if (!go) return 0;
  if (env_id.empty()) throw std::invalid_argument("--env is required: the task the checkpoint was trained on");
  if (episodes < 1 || episodes > 1000) throw std::invalid_argument("--episodes must be in [1, 1000]");
  if (max_steps < 0) throw std::invalid_argument("--max-steps must be >= 1");
  render::videoKindOf(o.output);  // a bad extension before any work

  node::CheckpointReader reader;
  node::openCheckpoint(checkpoint, reader);  // verified whole; names the file and the fault
  algo::TrainerConfig config = algo::Trainer::peekConfig(reader.stream);
  config.policy_only = true;  // no replay buffer: acting needs none
  if (which.empty()) which = algo::findAlgorithm(config.algo).default_policy;

  algo::MujocoEnv env(env_id, 1, env::ContactForces::kBenchmark, 1);  // throws with the valid ids
  const mjModel* m = env.pool().slot(0).model();
  render::OffscreenRenderer renderer(m, o.width, o.height, o.camera);
  const double fps = render::frameRate(o, env.spec().dt);
  render::VideoWriter video(o.output, o.width, o.height, fps, o.strip);
  RenderingEnv rendering(env, renderer, video, o, env_id, config.algo + " " + which, episodes, max_steps);
  auto trainer = algo::makeTrainer(config, rendering);
  try {
    trainer->load(reader.stream);
  } catch (const std::exception& e) {
    throw std::invalid_argument("checkpoint " + checkpoint + " is not a policy for --env " + env_id + ": " + e.what() +
                                " (render it with the --env it was trained on)");
  }
  reader.finish();
  const algo::Trainer::PolicyFn policy = trainer->evaluationPolicy(which);
  std::printf(
      "rendering the %s policy of %s (%s on %s, generation %ld, %ld steps): %d episode(s), %dx%d, a frame "
      "every %d step(s), %.3f fps, camera tracking %s (%s)\n",
      which.c_str(), reader.header.run_id.c_str(), config.algo.c_str(), env_id.c_str(),
      static_cast<long>(trainer->generation()), static_cast<long>(trainer->totalSteps()), episodes, o.width, o.height,
      rendering.spacing(), fps, renderer.trackedBody().c_str(), renderer.glDescription().c_str());
  std::fflush(stdout);
  trainer->evaluatePolicy(policy, episodes);
  video.close();
  std::printf("wrote %s: %zu frames, %dx%d\n", o.output.c_str(), video.framesInFile(), o.width, o.height);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::signal(SIGPIPE, SIG_IGN);  // a dying ffmpeg is reported, not fatal
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "render_policy: %s\n", e.what());
    return 1;
  }
}
