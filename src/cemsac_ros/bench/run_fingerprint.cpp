// run_fingerprint: a short in-process run of each algorithm (InvertedPendulum-v2, 2 env slots,
// reference_code profile so the warm-up, the update schedule and the CEM all run, small networks,
// seed 3, OpenBLAS fp32), printing its steps, updates and every learning-curve point to 17
// digits. The same lines from two builds mean the same runs, bit for bit: issue 10's "compare a
// short run of each algorithm before and after" (docs/learning_core.md). A few seconds.
//   rosrun cemsac_ros run_fingerprint
#include <algorithm>
#include <cstdio>
#include <string>

#include "cemsac/algo/trainer.hpp"
#include "cemsac/env/mujoco_env.hpp"

using namespace cemsac;

int main() {
  // the learning curve of each algorithm
  for (const char* algo : {"cem_sac", "sac", "cem", "cem_td3"}) {
    algo::TrainerConfig c = algo::TrainerConfig::defaults(algo, "reference_code");
    c.budget = algo == std::string("cem") ? 6000 : 3000;
    c.seed = 3;
    c.hidden = {32, 32};
    c.warmup_steps = std::min<int64_t>(c.warmup_steps, 500);
    c.learning_starts = 100;
    c.td3_start_steps = 500;
    c.population = 4;
    c.eval_episodes = 2;
    c.gemm_backend = nn::gemm_backend::kOpenBlas;
    algo::MujocoEnv env("InvertedPendulum-v2", 2);
    auto t = algo::makeTrainer(c, env);
    while (!t->done()) t->runGeneration();
    std::printf("%s steps=%lld updates=%lld", algo, (long long)t->totalSteps(), (long long)t->updates());
    for (const auto& p : t->curve()) std::printf(" %.17g", p.return_mean);
    std::printf("\n");
  }
}
