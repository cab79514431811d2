#include "cemsac/rl/action_box.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cemsac::rl {

ActionBox ActionBox::symmetric(int dim, double bound) {
  ActionBox b;
  b.low.assign(dim > 0 ? dim : 0, -bound);
  b.high.assign(dim > 0 ? dim : 0, bound);
  return b;
}

void ActionBox::validate() const {
  if (low.empty()) throw std::invalid_argument("action box: low is empty; give one bound per action dimension");
  if (low.size() != high.size()) {
    throw std::invalid_argument("action box: low has " + std::to_string(low.size()) + " entries, high has " +
                                std::to_string(high.size()) + "; give the same number");
  }
  for (size_t j = 0; j < low.size(); ++j) {
    if (!std::isfinite(low[j]) || !std::isfinite(high[j]) || !(low[j] < high[j])) {
      std::ostringstream s;
      s << "action box: dimension " << j << " has low = " << low[j] << ", high = " << high[j]
        << "; bounds must be finite with low < high";
      throw std::invalid_argument(s.str());
    }
  }
}

}  // namespace cemsac::rl
