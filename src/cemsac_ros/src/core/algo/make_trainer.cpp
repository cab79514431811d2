#include "cemsac/algo/algorithm.hpp"
#include "cemsac/algo/policies.hpp"
#include "cemsac/algo/trainer.hpp"
#include "cemsac/nn/gemm/backend.hpp"

#include <stdexcept>

namespace cemsac::algo {

void unknownPolicy(const std::string& which, const std::string& algo, const char* choices) {
  throw std::invalid_argument("unknown policy '" + which + "' for " + algo + ": choose one of " + choices);
}

std::unique_ptr<Trainer> makeTrainer(const TrainerConfig& config, Env& env) {
  // an algo the registry does not hold fails here, naming the ones it holds
  config.validate();
  // the configured GEMM backend is checked first: refuse to train on kernels that compute wrong
  // results
  const std::string gemm_problem = nn::gemmSelfCheck(config.gemmConfig());
  if (!gemm_problem.empty()) throw std::runtime_error(gemm_problem);
  // each network takes config.gemmConfig() from the trainer that builds it (sacConfig(),
  // td3Config(), the policies' workspaces): nothing process-wide is set
  return findAlgorithm(config.algo).make(config, env);
}

}  // namespace cemsac::algo
