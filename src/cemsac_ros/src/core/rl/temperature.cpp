#include "cemsac/rl/temperature.hpp"

#include <cmath>
#include <stdexcept>

#include "cemsac/util/binary_io.hpp"

namespace cemsac::rl {

const char* toString(AlphaStrategy s) {
  switch (s) {
    case AlphaStrategy::kFixed:
      return "fixed";
    case AlphaStrategy::kAuto:
      return "auto";
  }
  return "?";
}

namespace {
nn::AdamConfig adamWithLr(double lr) {
  nn::AdamConfig c;
  c.lr = lr;
  return c;
}
}  // namespace

Temperature::Temperature(AlphaStrategy strategy, double initial_alpha, double target_entropy, double lr)
    : strategy_(strategy),
      log_alpha_(std::log(initial_alpha)),
      alpha_(initial_alpha),
      target_entropy_(target_entropy),
      adam_(1, adamWithLr(lr)) {
  if (!(initial_alpha > 0) || !std::isfinite(initial_alpha)) {
    throw std::invalid_argument("Temperature: initial alpha = " + std::to_string(initial_alpha) +
                                " must be finite and > 0");
  }
}

double Temperature::update(double mean_logp) {
  if (strategy_ == AlphaStrategy::kFixed) return 0.0;
  const double j = loss(log_alpha_, mean_logp, target_entropy_);
  const double g = lossGradient(mean_logp, target_entropy_);
  adam_.step(&log_alpha_, &g);
  alpha_ = std::exp(log_alpha_);
  return j;
}

void Temperature::save(std::ostream& os) const {
  util::io::writeHeader(os, "CSALPHA", 1);
  util::io::writePod<int32_t>(os, strategy_ == AlphaStrategy::kFixed ? 0 : 1);
  util::io::writePod<double>(os, log_alpha_);
  util::io::writePod<double>(os, alpha_);
  util::io::writePod<double>(os, target_entropy_);
  adam_.save(os);
}

void Temperature::load(std::istream& is) {
  util::io::readHeader(is, "CSALPHA", 1, "Temperature");
  util::io::readExpect<int32_t>(is, strategy_ == AlphaStrategy::kFixed ? 0 : 1,
                                "Temperature: alpha strategy (0 fixed, 1 auto)");
  const double la = util::io::readPod<double>(is, "Temperature: log alpha");
  const double a = util::io::readPod<double>(is, "Temperature: alpha");
  const double te = util::io::readPod<double>(is, "Temperature: target entropy");
  adam_.load(is);
  log_alpha_ = la;
  alpha_ = a;
  target_entropy_ = te;
}

}  // namespace cemsac::rl
