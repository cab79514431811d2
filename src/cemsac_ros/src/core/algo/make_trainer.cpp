#include "cemsac/algo/cem_sac_trainer.hpp"
#include "cemsac/algo/cem_td3_trainer.hpp"
#include "cemsac/algo/cem_trainer.hpp"
#include "cemsac/algo/policies.hpp"
#include "cemsac/algo/sac_trainer.hpp"
#include "cemsac/nn/gemm_backend.hpp"

#include <stdexcept>

namespace cemsac::algo {

void unknownPolicy(const std::string& which, const std::string& algo, const char* choices) {
  throw std::invalid_argument("unknown policy '" + which + "' for " + algo + ": choose one of " + choices);
}

std::unique_ptr<Trainer> makeTrainer(const TrainerConfig& config, Env& env) {
  config.validate();
  // the networks are built with the configured GEMM backend, checked first: refuse to train on
  // kernels that compute wrong results
  const std::string gemm_problem = nn::gemmSelfCheck(config.gemmConfig());
  if (!gemm_problem.empty()) throw std::runtime_error(gemm_problem);
  const nn::ScopedGemm gemm(config.gemmConfig());
  if (config.algo == Algo::kCemSac) return std::make_unique<CemSacTrainer>(config, env);
  if (config.algo == Algo::kSac) return std::make_unique<SacTrainer>(config, env);
  if (config.algo == Algo::kCem) return std::make_unique<CemTrainer>(config, env);
  return std::make_unique<CemTd3Trainer>(config, env);
}

}  // namespace cemsac::algo
