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
  // validate(), then dim(): the output size of an actor built on this box.
  int validatedDim() const {
    validate();
    return dim();
  }

  // Every dimension's centre and half width in the actors' scalar type (the squashing's two
  // vectors, rounded once when an actor is built).
  template <class S>
  std::vector<S> centres() const {
    std::vector<S> v;
    for (int j = 0; j < dim(); ++j) v.push_back(static_cast<S>(centre(j)));
    return v;
  }
  template <class S>
  std::vector<S> halfWidths() const {
    std::vector<S> v;
    for (int j = 0; j < dim(); ++j) v.push_back(static_cast<S>(halfWidth(j)));
    return v;
  }
};

}  // namespace cemsac::rl
