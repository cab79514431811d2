// The action box [low, high]^A of a task (the actuator ctrlrange), in env units.
//
// Actors squash to the box with a = centre + half_width * tanh(u), i.e.
// a = low + (tanh(u) + 1) / 2 * (high - low); the critics see env-unit actions (Humanoid:
// +-0.4). Nothing here assumes a +-1 box.
#pragma once

#include <string>
#include <vector>

namespace cemsac::rl {

struct ActionBox {
  std::vector<double> low;   // per dimension, finite
  std::vector<double> high;  // per dimension, finite, > low

  int dim() const { return static_cast<int>(low.size()); }
  double centre(int j) const { return 0.5 * (low[j] + high[j]); }
  double halfWidth(int j) const { return 0.5 * (high[j] - low[j]); }

  // [-bound, bound]^dim
  static ActionBox symmetric(int dim, double bound);

  // Throws std::invalid_argument naming the bad dimension and value.
  void validate() const;
};

}  // namespace cemsac::rl
