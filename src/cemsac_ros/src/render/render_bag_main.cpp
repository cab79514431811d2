// render_bag: a video of the motion recorded in a bag of env states (evaluate.launch's bag, or
// any recording of an env server's ~state): each recorded qpos of one slot placed by forward
// kinematics (no stepping) and drawn like render_policy draws (episode, step and the return so
// far on the frames).
//
//   rosrun cemsac_ros render_bag BAG -o run.mp4 [--env ENV] [--slot 0] [--episode E]
//
// Exit codes: 0 written; 1 bad arguments or bag, nothing to render, or a failed encode.
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <csignal>
#include <cstdio>
#include <map>
#include <stdexcept>

#include <cemsac_msgs/EnvState.h>
#include <cemsac_msgs/RunConfig.h>
#include <mujoco_env_server/scene.hpp>
#include <mujoco_env_server/task.hpp>

#include "render_common.hpp"
#include "video_writer.hpp"

namespace {

using namespace cemsac;

const char* kUsage =
    "usage: render_bag BAG -o OUTPUT [options]\n"
    "  --env ENV           the task (default: from the bag's /cemsac/evaluated_run or /cemsac/config)\n"
    "  --topic T           the EnvState topic (/env/state)\n"
    "  --slot S            the env slot to render (0)\n"
    "  --episode E         only this episode of the slot (default: all, one after the other)\n";

int run(int argc, char** argv) {
  std::string bag_path, env_id, topic = "/env/state";
  int slot = 0;
  long only_episode = -1;
  render::VideoOptions o;
  const bool go = render::parseCommandLine(argc, argv, kUsage, "bag", o, bag_path,
                                           [&](const std::string& a, const render::OptionValue& value) {
                                             if (a == "--env")
                                               env_id = value();
                                             else if (a == "--topic")
                                               topic = value();
                                             else if (a == "--slot")
                                               slot = render::toInt(a, value());
                                             else if (a == "--episode")
                                               only_episode = render::toInt(a, value());
                                             else
                                               return false;
                                             return true;
                                           });
  if (!go) return 0;
  render::videoKindOf(o.output);

  rosbag::Bag bag;
  try {
    bag.open(bag_path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw std::invalid_argument("bag " + bag_path + " cannot be read (" + e.what() + ")");
  }
  if (env_id.empty()) {
    rosbag::View cv(bag, rosbag::TopicQuery(std::vector<std::string>{"/cemsac/evaluated_run", "/cemsac/config"}));
    for (const rosbag::MessageInstance& mi : cv) {
      auto c = mi.instantiate<cemsac_msgs::RunConfig>();
      if (c && !c->env_id.empty()) {
        env_id = c->env_id;
        break;
      }
    }
    if (env_id.empty()) {
      throw std::invalid_argument("bag " + bag_path +
                                  " does not name its task (no /cemsac/evaluated_run or "
                                  "/cemsac/config): give --env");
    }
  }
  const env::LoadedTask task = env::loadTask(env_id);
  const mjModel* m = task.model.get();
  const double dt = m->opt.timestep * task.task->spec().frame_skip;
  env::Scene scene(m);
  render::OffscreenRenderer renderer(m, o.width, o.height, o.camera);
  const int spacing = render::frameSpacing(o, dt);
  render::VideoWriter video(o.output, o.width, o.height, render::frameRate(o, dt), o.strip);
  std::vector<uint8_t> rgb(static_cast<size_t>(o.width) * o.height * 3);

  rosbag::View view(bag, rosbag::TopicQuery(topic));
  if (view.size() == 0) throw std::invalid_argument("bag " + bag_path + " has no messages on " + topic);
  size_t states = 0;
  std::map<uint32_t, double> returns;
  for (const rosbag::MessageInstance& mi : view) {
    auto s = mi.instantiate<cemsac_msgs::EnvState>();
    if (!s) throw std::invalid_argument(topic + " in " + bag_path + " does not hold cemsac_msgs/EnvState messages");
    if (static_cast<int>(s->env_index) != slot) continue;
    if (only_episode >= 0 && s->episode != only_episode) continue;
    if (s->qpos.size() != static_cast<size_t>(m->nq)) {
      throw std::invalid_argument(
          "a state in " + bag_path + " has " + std::to_string(s->qpos.size()) + " qpos values but " + env_id +
          " has nq=" + std::to_string(m->nq) +
          (s->qpos.empty() ? ": the bag was recorded before states carried qpos" : ": give the right --env"));
    }
    ++states;
    double& ret = returns[s->episode];
    ret += s->reward;
    if (!render::frameDue(static_cast<int>(s->episode_step), spacing, s->terminated || s->truncated) &&
        s->episode_step != 1) {
      continue;
    }
    scene.applyQpos(s->qpos.data(), /*for_rendering=*/true);
    std::string left, right;
    if (o.overlay) {
      left = env_id + "\nepisode\nstep\nreturn";
      right = "bag\n" + std::to_string(s->episode) + "\n" + std::to_string(s->episode_step) + "\n" +
              render::fmt("%.1f", ret);
    }
    renderer.render(scene.data(), left, right, rgb.data());
    video.add(rgb.data());
  }
  if (states == 0) {
    throw std::invalid_argument("bag " + bag_path + " has no states of slot " + std::to_string(slot) +
                                (only_episode >= 0 ? " in episode " + std::to_string(only_episode) : std::string()) +
                                " on " + topic);
  }
  video.close();
  for (const auto& [ep, ret] : returns) std::printf("episode %u: return %.3f\n", ep, ret);
  std::printf("wrote %s: %zu frames of %zu states, %dx%d\n", o.output.c_str(), video.framesInFile(), states, o.width,
              o.height);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::signal(SIGPIPE, SIG_IGN);
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "render_bag: %s\n", e.what());
    return 1;
  }
}
