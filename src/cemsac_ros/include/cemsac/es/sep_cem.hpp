// Separable cross-entropy method (Algorithm 2, the CEM-RL variant) as ask/tell over flat float
// genomes (an actor's whole parameter buffer). Fitness is maximised (episode returns).
//
// State: mean mu and diagonal variance var (double), extra variance eps, generation g, the elite.
// Init: var = variance_init (the trainer parameter `sigma_init`; std = sqrt(1e-3) ~ 0.0316 by default), eps = eps_init.
//
// ask(rng, n): n genomes z = mu + sqrt(var) * e, e ~ N(0, I), computed in double and rounded
//   to float. Antithetic (default) applies only when n is even (the spec; CEM-RL's and the
//   CEM-SAC authors' sepCEM.ask: `if antithetic and not pop_size % 2`): draws e_1..e_p,
//   p = n/2, give genomes 0..p-1 = mu + sqrt(var) e_k and genomes p..2p-1 = mu - sqrt(var) e_k
//   (genome k mirrors genome k+p). An odd n (CEM-SAC's N/2 = 5) gets n plain draws. RNG use:
//   dim() normals per draw, draws in genome order, independent of elitism. Elitism (default):
//   once a tell() has happened, the last genome is replaced by the previous generation's best
//   (the random draw for it is still consumed); with an even antithetic n this leaves its
//   mirror unpaired.
// tell(genomes, fitness): m >= Ne genomes, sorted best first (stable; NaN counts as worst); with
//   weights w_i = log((Ne+1)/i) / sum_k log((Ne+1)/k), i = 1..Ne (Ne = parents, default
//   population/2, independent of m so CEM-SAC can tell 10 merged individuals with Ne = 5):
//     mu'  = sum_i w_i z_i
//     var' = c * sum_i w_i (z_i - mu)^2 + eps,  c = 1 (paper) or 1/Ne (VarianceRule::kCemRlCode)
//   (mu is the old mean), g += 1, and the best z becomes the elite. The extra variance follows
//   eps <- eps_decay * eps + (1 - eps_decay) * eps_final once per tell(), either after it is
//   added (EpsOrder::kAddThenDecay, the paper's eps_t: eps_0 = eps_init is used in the first
//   update) or before (EpsOrder::kDecayThenAdd, the CEM-RL code's `self.damp = ...` before
//   `self.cov = ... + self.damp`: the first update adds eps_1). eps() is the value held
//   between updates (eps_init before the first) in both orders.
#pragma once

#include <cstddef>
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include <cemsac_common/rng.hpp>

namespace cemsac::es {

enum class VarianceRule { kPaper, kCemRlCode };
const char* toString(VarianceRule r);

enum class EpsOrder { kAddThenDecay, kDecayThenAdd };
const char* toString(EpsOrder o);

// Defaults: paper Table II and the spec.
struct CemConfig {
  int population = 10;          // genomes per ask() by default, >= 1
  int parents = 0;              // Ne, the elites used by tell(); 0 = population / 2
  double variance_init = 1e-3;  // initial variance (not std), > 0; the trainer parameter `sigma_init`
  double eps_init = 1e-3;       // initial extra variance, >= 0
  double eps_final = 1e-5;      // extra variance limit, >= 0
  double eps_decay = 0.95;      // eps <- decay eps + (1 - decay) eps_final, in [0, 1]
  bool antithetic = true;       // mirrored pairs
  bool elitism = true;          // previous best replaces the last sample (paper: on)
  VarianceRule variance_rule = VarianceRule::kPaper;
  EpsOrder eps_order = EpsOrder::kAddThenDecay;  // the paper's eps_t; the CEM-RL code decays first

  // Throws std::invalid_argument naming the field, the value and the allowed range.
  void validate() const;
  int resolvedParents() const { return parents > 0 ? parents : population / 2; }
};

class SepCem {
 public:
  SepCem(const CemConfig& config, const std::vector<float>& mean0);
  SepCem(const CemConfig& config, const float* mean0, size_t dim);

  size_t dim() const { return mean_.size(); }
  const CemConfig& config() const { return config_; }
  int parents() const { return config_.resolvedParents(); }

  // The genomes of one generation (see the header comment). n >= 1.
  void ask(Rng& rng, int n, std::vector<std::vector<float>>& out) const;
  std::vector<std::vector<float>> ask(Rng& rng, int n) const;
  std::vector<std::vector<float>> ask(Rng& rng) const { return ask(rng, config_.population); }

  // Update from evaluated genomes (pointers to dim() floats each); throws std::invalid_argument
  // when sizes differ or fewer than parents() genomes are given.
  void tell(const std::vector<const float*>& genomes, const std::vector<double>& fitness);
  void tell(const std::vector<std::vector<float>>& genomes, const std::vector<double>& fitness);

  const std::vector<double>& mean() const { return mean_; }
  const std::vector<double>& variance() const { return var_; }
  std::vector<float> meanGenome() const;
  double eps() const { return eps_; }
  int64_t generation() const { return generation_; }
  bool hasElite() const { return has_elite_; }
  const std::vector<float>& elite() const { return elite_; }
  double eliteFitness() const { return elite_fitness_; }

  // w_i = log((ne+1)/i), normalised to sum 1 (ne = 5: 0.4295, 0.2634, 0.1662, 0.0972, 0.0437).
  static std::vector<double> weights(int ne);

  // Checkpoint of mean, variance, eps, generation and elite; load() requires the same dim().
  void save(std::ostream& os) const;
  void load(std::istream& is);

 private:
  CemConfig config_;
  std::vector<double> mean_, var_;
  double eps_;
  int64_t generation_ = 0;
  bool has_elite_ = false;
  std::vector<float> elite_;
  double elite_fitness_ = 0;
};

}  // namespace cemsac::es
