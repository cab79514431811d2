// make_test_checkpoint: a short in-process training run saved as the trainer node saves its
// checkpoints (checkpoint_file.hpp), for the tests of render_policy.
//
//   make_test_checkpoint --env Hopper-v3 --algo cem --budget 3000 -o run.ckpt [--seed 0]
#include <cstdio>
#include <stdexcept>
#include <string>

#include "../../src/node/checkpoint_file.hpp"
#include "cemsac/algo/trainer.hpp"
#include "cemsac/env/mujoco_env.hpp"

int main(int argc, char** argv) {
  using namespace cemsac;
  std::string env_id = "InvertedPendulum-v2", algo_name = "cem", out;
  long budget = 2000, seed = 0, capacity = 10000;
  bool with_spec = true, inline_replay = false;
  try {
    for (int i = 1; i + 1 < argc; i += 2) {
      const std::string a = argv[i], v = argv[i + 1];
      if (a == "--env")
        env_id = v;
      else if (a == "--algo")
        algo_name = v;
      else if (a == "--budget")
        budget = std::stol(v);
      else if (a == "--seed")
        seed = std::stol(v);
      else if (a == "--capacity")
        capacity = std::stol(v);
      else if (a == "--spec")
        with_spec = v != "0";
      else if (a == "--replay")
        inline_replay = v == "inline";
      else if (a == "-o")
        out = v;
      else
        throw std::invalid_argument("unknown option " + a);
    }
    if (out.empty()) throw std::invalid_argument("-o CHECKPOINT is required");
    algo::TrainerConfig c = algo::TrainerConfig::defaults(algo_name, "paper");
    c.seed = seed;
    c.budget = budget;
    c.eval_episodes = 1;
    c.checkpoint_replay = inline_replay;
    c.replay_capacity = capacity;
    c.actor_step_budget = 200;
    c.warmup_steps = std::min<int64_t>(c.warmup_steps, 500);
    c.td3_start_steps = std::min<int64_t>(c.td3_start_steps, 500);
    c.validate();
    algo::MujocoEnv env(env_id, 2, env::ContactForces::kBenchmark, 1);
    auto trainer = algo::makeTrainer(c, env);
    while (!trainer->done()) trainer->runGeneration();
    node::CheckpointHeader header;
    header.run_id = "test_" + env_id + "_" + algo_name;
    header.has_spec = with_spec;
    header.spec = env.spec();
    node::writeCheckpoint(out, header, [&](std::ostream& os) { trainer->save(os); });
    std::printf("%s: %s on %s, %ld steps, generation %ld, best fitness %.3f\n", out.c_str(), algo_name.c_str(),
                env_id.c_str(), static_cast<long>(trainer->totalSteps()), static_cast<long>(trainer->generation()),
                trainer->bestFitness());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_test_checkpoint: %s\n", e.what());
    return 1;
  }
  return 0;
}
