#include "cemsac/algo/algorithm.hpp"

#include <deque>
#include <stdexcept>

#include "cemsac/algo/cem_sac_trainer.hpp"
#include "cemsac/algo/cem_td3_trainer.hpp"
#include "cemsac/algo/cem_trainer.hpp"
#include "cemsac/algo/sac_trainer.hpp"

namespace cemsac::algo {
namespace {

// The shipped algorithms, in the order algos() lists them (the method, then its baselines).
// A new algorithm is one line here (docs/extending.md).
std::vector<Algorithm> builtinAlgorithms() {
  return {
      cemSacAlgorithm(),
      sacAlgorithm(),
      cemAlgorithm(),
      cemTd3Algorithm(),
  };
}

struct Registry {
  // a deque: findAlgorithm()'s references stay valid when a test registers one more
  std::deque<Algorithm> records;
  std::vector<std::string> names;

  void add(const Algorithm& a) {
    const bool plain =
        !a.name.empty() && a.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") == std::string::npos;
    if (!plain) {
      throw std::invalid_argument("algorithm name '" + a.name +
                                  "' is not allowed: use lower-case letters, digits and '_' (it names files)");
    }
    for (const auto& n : names) {
      if (n == a.name) throw std::invalid_argument("algorithm '" + a.name + "' is registered already");
    }
    if (!a.set_defaults || !a.make) {
      throw std::invalid_argument("algorithm '" + a.name + "' needs set_defaults and make");
    }
    records.push_back(a);
    names.push_back(a.name);
  }
};

Registry& registry() {
  static Registry r = [] {
    Registry fresh;
    for (const auto& a : builtinAlgorithms()) fresh.add(a);
    return fresh;
  }();
  return r;
}

}  // namespace

void registerAlgorithm(const Algorithm& algorithm) { registry().add(algorithm); }

const Algorithm& findAlgorithm(const std::string& name) {
  Registry& r = registry();
  for (const auto& a : r.records) {
    if (a.name == name) return a;
  }
  std::string known;
  for (const auto& n : r.names) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown algo '" + name + "': valid algos are " + known);
}

const std::vector<std::string>& algorithmNames() { return registry().names; }

void requireReluNetworks(const TrainerConfig& c) {
  const auto reluOnly = [&c](const char* key, nn::Activation value) {
    if (value == nn::Activation::kRelu) return;
    throw std::invalid_argument("parameter '" + std::string(key) + "' = '" + nn::toString(value) +
                                "' is not allowed for " + c.algo +
                                ": SAC's actor and critics use relu (the paper's networks); set it to relu or "
                                "leave it out");
  };
  reluOnly("actor_activation", c.actor_activation);
  reluOnly("critic_activation", c.critic_activation);
}

void requireFinishedGenerations(const TrainerConfig& c) {
  if (c.budget_rule == BudgetRule::kFinishGeneration) return;
  throw std::invalid_argument("parameter 'budget_rule' = 'cut_generation' is not allowed for " + c.algo +
                              ": CEM and CEM-TD3 always finish a started generation (CEM-RL's rule); set it to "
                              "finish_generation or leave it out");
}

void useCemRlCodeCem(TrainerConfig& c) {
  c.variance_rule = es::VarianceRule::kCemRlCode;
  c.eps_order = es::EpsOrder::kDecayThenAdd;
}

void setCemRlDefaults(Profile profile, TrainerConfig& c) {
  const bool code = profile == Profile::kReferenceCode;
  if (code) useCemRlCodeCem(c);
  // the paper keeps CEM-RL's settings except the sizes
  c.actor_activation = rl::Td3Config{}.actor_activation;
  c.critic_activation = rl::Td3Config{}.critic_activation;
  c.budget_rule = BudgetRule::kFinishGeneration;
  c.elitism = false;
  c.eval_every = code ? 5000 : 0;
}

}  // namespace cemsac::algo
