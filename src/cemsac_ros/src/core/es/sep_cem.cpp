#include "cemsac/es/sep_cem.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "../core_support.hpp"
#include "cemsac/util/binary_io.hpp"

namespace cemsac::es {

namespace {
using detail::numberText;
void fail(const std::string& field, const std::string& value, const std::string& allowed) {
  throw std::invalid_argument("CemConfig." + field + " = " + value + " is invalid; " + allowed);
}
}  // namespace

const char* toString(VarianceRule r) {
  switch (r) {
    case VarianceRule::kPaper:
      return "paper";
    case VarianceRule::kCemRlCode:
      return "cemrl_code";
  }
  return "?";
}

const char* toString(EpsOrder o) {
  switch (o) {
    case EpsOrder::kAddThenDecay:
      return "add_then_decay";
    case EpsOrder::kDecayThenAdd:
      return "decay_then_add";
  }
  return "?";
}

void CemConfig::validate() const {
  if (population < 1) fail("population", std::to_string(population), "use a value >= 1 (paper 10)");
  if (parents < 0) fail("parents", std::to_string(parents), "use a value >= 1, or 0 for population / 2");
  if (resolvedParents() < 1) {
    fail("parents", std::to_string(parents),
         "population / 2 is 0 for population " + std::to_string(population) + "; set parents >= 1 or population >= 2");
  }
  if (!(variance_init > 0) || !std::isfinite(variance_init)) {
    fail("variance_init", numberText(variance_init), "use a finite variance > 0 (paper 1e-3, a variance, not a std)");
  }
  if (!(eps_init >= 0) || !std::isfinite(eps_init))
    fail("eps_init", numberText(eps_init), "use a finite value >= 0 (paper 1e-3)");
  if (!(eps_final >= 0) || !std::isfinite(eps_final))
    fail("eps_final", numberText(eps_final), "use a finite value >= 0 (paper 1e-5)");
  if (!(eps_decay >= 0 && eps_decay <= 1))
    fail("eps_decay", numberText(eps_decay), "use a value in [0, 1] (paper 0.95)");
}

std::vector<double> SepCem::weights(int ne) {
  std::vector<double> w(ne > 0 ? ne : 0);
  for (int i = 1; i <= ne; ++i) w[i - 1] = std::log((ne + 1.0) / i);
  const double s = std::accumulate(w.begin(), w.end(), 0.0);
  for (double& x : w) x /= s;
  return w;
}

SepCem::SepCem(const CemConfig& config, const std::vector<float>& mean0) : SepCem(config, mean0.data(), mean0.size()) {}

SepCem::SepCem(const CemConfig& config, const float* mean0, size_t dim) : config_(config), eps_(config.eps_init) {
  config_.validate();
  if (dim == 0) throw std::invalid_argument("SepCem: the genome dimension is 0");
  mean_.assign(mean0, mean0 + dim);
  var_.assign(dim, config.variance_init);
}

void SepCem::ask(Rng& rng, int n, std::vector<std::vector<float>>& out) const {
  if (n < 1) throw std::invalid_argument("SepCem::ask: n = " + std::to_string(n) + " must be >= 1");
  const size_t d = dim();
  out.resize(n);
  for (auto& g : out) g.resize(d);
  // mirrored pairs only for an even count (the spec, and CEM-RL's ask); an odd count is all plain
  const int pairs = config_.antithetic && n % 2 == 0 ? n / 2 : 0;
  // mirrored pairs: genome k and genome k + pairs share one draw with opposite signs
  for (int k = 0; k < pairs; ++k) {
    float* plus = out[k].data();
    float* minus = out[k + pairs].data();
    for (size_t i = 0; i < d; ++i) {
      const double step = std::sqrt(var_[i]) * rng.normal();
      plus[i] = static_cast<float>(mean_[i] + step);
      minus[i] = static_cast<float>(mean_[i] - step);
    }
  }
  for (int k = 2 * pairs; k < n; ++k) {
    float* z = out[k].data();
    for (size_t i = 0; i < d; ++i) z[i] = static_cast<float>(mean_[i] + std::sqrt(var_[i]) * rng.normal());
  }
  if (config_.elitism && has_elite_) out[n - 1] = elite_;
}

std::vector<std::vector<float>> SepCem::ask(Rng& rng, int n) const {
  std::vector<std::vector<float>> out;
  ask(rng, n, out);
  return out;
}

void SepCem::tell(const std::vector<std::vector<float>>& genomes, const std::vector<double>& fitness) {
  std::vector<const float*> p;
  p.reserve(genomes.size());
  for (size_t k = 0; k < genomes.size(); ++k) {
    if (genomes[k].size() != dim()) {
      throw std::invalid_argument("SepCem::tell: genome " + std::to_string(k) + " has " +
                                  std::to_string(genomes[k].size()) + " values, expected " + std::to_string(dim()));
    }
    p.push_back(genomes[k].data());
  }
  tell(p, fitness);
}

void SepCem::tell(const std::vector<const float*>& genomes, const std::vector<double>& fitness) {
  const int ne = parents();
  if (genomes.size() != fitness.size()) {
    throw std::invalid_argument("SepCem::tell: " + std::to_string(genomes.size()) + " genomes but " +
                                std::to_string(fitness.size()) + " fitness values");
  }
  if (static_cast<int>(genomes.size()) < ne) {
    throw std::invalid_argument("SepCem::tell: " + std::to_string(genomes.size()) +
                                " genomes, fewer than parents = " + std::to_string(ne) + " (CemConfig.parents)");
  }
  for (size_t k = 0; k < genomes.size(); ++k) {
    if (!genomes[k]) throw std::invalid_argument("SepCem::tell: genome " + std::to_string(k) + " is null");
  }
  // best first; stable, NaN worst
  std::vector<int> order(genomes.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const double fa = fitness[a], fb = fitness[b];
    if (std::isnan(fb)) return !std::isnan(fa);
    return fa > fb;
  });
  const std::vector<double> w = weights(ne);
  const double c = config_.variance_rule == VarianceRule::kCemRlCode ? 1.0 / ne : 1.0;
  const size_t d = dim();
  const auto decay = [this] { eps_ = config_.eps_decay * eps_ + (1.0 - config_.eps_decay) * config_.eps_final; };
  if (config_.eps_order == EpsOrder::kDecayThenAdd) decay();
  for (size_t i = 0; i < d; ++i) {
    const double mu_old = mean_[i];
    double mu = 0, v = 0;
    for (int k = 0; k < ne; ++k) {
      const double z = genomes[order[k]][i];
      mu += w[k] * z;
      v += w[k] * (z - mu_old) * (z - mu_old);
    }
    mean_[i] = mu;
    var_[i] = c * v + eps_;
  }
  if (config_.eps_order == EpsOrder::kAddThenDecay) decay();
  ++generation_;
  elite_.assign(genomes[order[0]], genomes[order[0]] + d);
  elite_fitness_ = fitness[order[0]];
  has_elite_ = true;
}

std::vector<float> SepCem::meanGenome() const {
  std::vector<float> g(mean_.size());
  for (size_t i = 0; i < g.size(); ++i) g[i] = static_cast<float>(mean_[i]);
  return g;
}

void SepCem::save(std::ostream& os) const {
  util::io::writeHeader(os, "CSSEPCEM", 1);
  util::io::writePod<uint64_t>(os, dim());
  util::io::writeVector(os, mean_);
  util::io::writeVector(os, var_);
  util::io::writePod<double>(os, eps_);
  util::io::writePod<int64_t>(os, generation_);
  util::io::writePod<uint8_t>(os, has_elite_ ? 1 : 0);
  util::io::writeVector(os, has_elite_ ? elite_ : std::vector<float>());
  util::io::writePod<double>(os, elite_fitness_);
  util::io::checkStream(os, "SepCem: save");
}

void SepCem::load(std::istream& is) {
  util::io::readHeader(is, "CSSEPCEM", 1, "SepCem");
  util::io::readExpect<uint64_t>(is, dim(), "SepCem: genome dimension");
  std::vector<double> m(dim()), v(dim());
  util::io::readArray(is, m.data(), m.size(), "SepCem: mean");
  util::io::readArray(is, v.data(), v.size(), "SepCem: variance");
  const double eps = util::io::readPod<double>(is, "SepCem: eps");
  const int64_t gen = util::io::readPod<int64_t>(is, "SepCem: generation");
  const bool has_elite = util::io::readPod<uint8_t>(is, "SepCem: elite flag") != 0;
  std::vector<float> elite(has_elite ? dim() : 0);
  util::io::readArray(is, elite.data(), elite.size(), "SepCem: elite");
  const double ef = util::io::readPod<double>(is, "SepCem: elite fitness");
  mean_.swap(m);
  var_.swap(v);
  eps_ = eps;
  generation_ = gen;
  has_elite_ = has_elite;
  elite_.swap(elite);
  elite_fitness_ = ef;
}

}  // namespace cemsac::es
