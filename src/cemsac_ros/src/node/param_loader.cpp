#include "param_loader.hpp"

#include <optional>
#include <string>
#include <vector>

namespace cemsac::node {
namespace {

// Every field of the configuration through the reader: a parameter that is set replaces the
// default, one of the wrong type throws. Ranges are validate()'s, except that a list's elements
// are checked here, where they still are 64-bit (a 2^32 would wrap in the config's int).
class ConfigReader : public algo::ParamVisitor {
 public:
  explicit ConfigReader(common::ParamReader& params) : params_(params) {}

  void real(const char* key, double& value, double, double, const char* doc) override {
    if (auto v = params_.real(key, doc)) value = *v;
  }
  void integer(const char* key, int64_t& value, int64_t, int64_t, const char* doc) override {
    if (auto v = params_.integer(key, doc)) value = *v;
  }
  void flag(const char* key, bool& value, const char* doc) override {
    if (auto v = params_.flag(key, doc)) value = *v;
  }
  void choice(const char* key, algo::ChoiceRef value, const char* doc) override {
    if (auto v = params_.text(key, doc)) value.set(key, *v, doc);  // an unknown name throws, naming the valid ones
  }
  void intList(const char* key, std::vector<int>& value, int lo, int hi, const char* doc) override {
    const std::optional<std::vector<int64_t>> v = params_.intList(key, doc);
    if (!v) return;
    value.clear();
    for (size_t i = 0; i < v->size(); ++i) {
      value.push_back(static_cast<int>(
          common::checkInRange(std::string(key) + "[" + std::to_string(i) + "]", (*v)[i], int64_t{lo}, int64_t{hi})));
    }
  }

 private:
  common::ParamReader& params_;
};

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

algo::TrainerConfig loadTrainerConfig(common::ParamReader& params) {
  // the defaults are those of ~algo and ~profile (read again, as fields, by the visit)
  const std::string algo = params.text("algo", "the algorithm: one of " + joined(algo::TrainerConfig::algos()))
                               .value_or(algo::TrainerConfig{}.algo);
  const std::string profile = params.text("profile", "the defaults: one of " + joined(algo::TrainerConfig::profiles()))
                                  .value_or(toString(algo::kDefaultProfile));
  algo::TrainerConfig config = algo::TrainerConfig::defaults(algo, profile);
  ConfigReader reader(params);
  config.visit(reader);
  config.validate();
  return config;
}

}  // namespace cemsac::node
