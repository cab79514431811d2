#include "cemsac/env/env.hpp"

namespace cemsac::algo {

void Env::stepBatch(const double* actions, const std::vector<uint8_t>& active, double* obs,
                    std::vector<StepOutcome>& out) {
  const EnvSpec& s = spec();
  out.resize(s.num_slots);
  for (int i = 0; i < s.num_slots; ++i) {
    if (!active[i]) continue;
    out[i] = step(i, actions + static_cast<size_t>(i) * s.act_dim, obs + static_cast<size_t>(i) * s.obs_dim);
  }
}

}  // namespace cemsac::algo
