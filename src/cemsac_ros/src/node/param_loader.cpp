#include "param_loader.hpp"

#include <cmath>
#include <stdexcept>

#include <cemsac_common/param_text.hpp>

namespace cemsac::node {
namespace {

[[noreturn]] void wrongType(const std::string& key, const XmlRpc::XmlRpcValue& v, const char* wanted, const char* doc) {
  throw std::invalid_argument("parameter ~" + key + " is " + common::paramTypeName(v) + " but must be " + wanted +
                              " (" + doc + ")");
}

class RosReader : public algo::ParamVisitor {
 public:
  explicit RosReader(const ros::NodeHandle& pnh) : pnh_(pnh) {}
  std::set<std::string> keys;

  void real(const char* key, double& value, double, double, const char* doc) override {
    keys.insert(key);
    XmlRpc::XmlRpcValue v;
    if (!pnh_.getParam(key, v)) return;
    if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) {
      value = static_cast<double>(v);
    } else if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) {
      value = static_cast<int>(v);
    } else if (v.getType() == XmlRpc::XmlRpcValue::TypeString) {
      // "inf", "-inf", and numbers YAML 1.1 reads as strings (1e-05)
      const std::string text = v;
      char* end = nullptr;
      const double d = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0') wrongType(key, v, "a number", doc);
      value = d;
    } else {
      wrongType(key, v, "a number", doc);
    }
  }
  void integer(const char* key, int64_t& value, int64_t, int64_t, const char* doc) override {
    keys.insert(key);
    XmlRpc::XmlRpcValue v;
    if (!pnh_.getParam(key, v)) return;
    if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) {
      value = static_cast<int>(v);
    } else if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble && std::floor(double(v)) == double(v) &&
               std::abs(double(v)) < 9e15) {
      value = static_cast<int64_t>(static_cast<double>(v));  // 1e6 in YAML is a float
    } else if (v.getType() == XmlRpc::XmlRpcValue::TypeString) {
      // large integers arrive as strings from some launch files (roslaunch <param> with type="str")
      try {
        size_t used = 0;
        value = std::stoll(std::string(v), &used);
        if (used != std::string(v).size()) throw std::invalid_argument("trailing text");
      } catch (const std::exception&) {
        wrongType(key, v, "an integer", doc);
      }
    } else {
      wrongType(key, v, "an integer", doc);
    }
  }
  void flag(const char* key, bool& value, const char* doc) override {
    keys.insert(key);
    XmlRpc::XmlRpcValue v;
    if (!pnh_.getParam(key, v)) return;
    if (v.getType() != XmlRpc::XmlRpcValue::TypeBoolean) wrongType(key, v, "true or false", doc);
    value = static_cast<bool>(v);
  }
  void choice(const char* key, algo::ChoiceRef value, const char* doc) override {
    keys.insert(key);
    XmlRpc::XmlRpcValue v;
    if (!pnh_.getParam(key, v)) return;
    if (v.getType() != XmlRpc::XmlRpcValue::TypeString) wrongType(key, v, "a string", doc);
    value.set(key, static_cast<std::string>(v), doc);  // an unknown name throws, naming the valid ones
  }
  void intList(const char* key, std::vector<int>& value, int, int, const char* doc) override {
    keys.insert(key);
    XmlRpc::XmlRpcValue v;
    if (!pnh_.getParam(key, v)) return;
    if (v.getType() != XmlRpc::XmlRpcValue::TypeArray) wrongType(key, v, "a list of integers", doc);
    value.clear();
    for (int i = 0; i < v.size(); ++i) {
      if (v[i].getType() != XmlRpc::XmlRpcValue::TypeInt) wrongType(key, v[i], "a list of integers", doc);
      value.push_back(static_cast<int>(v[i]));
    }
  }

 private:
  const ros::NodeHandle& pnh_;
};

}  // namespace

algo::TrainerConfig loadTrainerConfig(const ros::NodeHandle& pnh, const std::set<std::string>& node_keys) {
  // algo and profile when the parameters are not set
  std::string algo = toString(algo::TrainerConfig{}.algo), profile = toString(algo::kDefaultProfile);
  pnh.getParam("algo", algo);
  pnh.getParam("profile", profile);
  algo::TrainerConfig config = algo::TrainerConfig::defaults(algo, profile);
  RosReader reader(pnh);
  config.visit(reader);

  // every private parameter must mean something
  std::vector<std::string> names;
  ros::param::getParamNames(names);
  const std::string prefix = pnh.getNamespace() + "/";
  for (const auto& full : names) {
    if (full.rfind(prefix, 0) != 0) continue;
    const std::string key = full.substr(prefix.size());
    const std::string top = key.substr(0, key.find('/'));
    if (!reader.keys.count(top) && !node_keys.count(top)) {
      throw std::invalid_argument(
          "unknown parameter ~" + key +
          ": not a trainer parameter (see `rosrun cemsac_ros cemsac_trainer --print-defaults`)");
    }
  }
  config.validate();
  return config;
}

}  // namespace cemsac::node
