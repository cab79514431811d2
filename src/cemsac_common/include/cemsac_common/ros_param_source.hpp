// The ROS side of param_reader.hpp: a ParamSource over a node's private ros::NodeHandle, and
// rosParamReader(pnh, node, see), the reader every node builds its parameters with.
//
// Templates over the NodeHandle and XmlRpcValue types rather than code that includes ROS, so that
// cemsac_common stays a header-only package without ROS: the nodes instantiate them (they include
// ROS), and the test instantiates them with XmlRpc's value and a stand-in NodeHandle.
#pragma once

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cemsac_common/param_reader.hpp"

// Only named, as the default value type below; the nodes' ROS headers define it.
namespace XmlRpc {
class XmlRpcValue;
}

namespace cemsac::common {

// A copy of an XmlRpcValue (or a type with its interface) as a ParamValue.
template <class Value>
ParamValue toParamValue(const Value& value) {
  Value v = value;  // XmlRpcValue's conversions are not const
  switch (v.getType()) {
    case Value::TypeBoolean:
      return ParamValue::ofBool(static_cast<bool&>(v));
    case Value::TypeInt:
      return ParamValue::ofInt(static_cast<int&>(v));
    case Value::TypeDouble:
      return ParamValue::ofDouble(static_cast<double&>(v));
    case Value::TypeString:
      return ParamValue::ofString(static_cast<std::string&>(v));
    case Value::TypeArray: {
      std::vector<ParamValue> items;
      for (int i = 0; i < v.size(); ++i) items.push_back(toParamValue(v[i]));
      return ParamValue::ofList(std::move(items));
    }
    case Value::TypeStruct: {
      std::vector<std::pair<std::string, ParamValue>> members;
      for (auto it = v.begin(); it != v.end(); ++it) members.emplace_back(it->first, toParamValue(it->second));
      return ParamValue::ofDictionary(std::move(members));
    }
    default:
      return ParamValue{};  // a date or binary data: no parameter of ours takes one
  }
}

// The private parameters of a node: `nh` is its private NodeHandle (ros::NodeHandle("~")).
template <class NodeHandle, class Value = XmlRpc::XmlRpcValue>
class NodeHandleParamSource final : public ParamSource {
 public:
  explicit NodeHandleParamSource(const NodeHandle& nh) : nh_(nh) {}

  std::optional<ParamValue> get(const std::string& key) const override {
    Value v;
    if (!nh_.getParam(key, v)) return std::nullopt;
    return toParamValue(v);
  }

  std::vector<std::string> keys() const override {
    std::vector<std::string> names, out;
    if (!nh_.getParamNames(names)) {
      throw std::runtime_error("cannot list the parameters on the ROS master to check those of " + nh_.getNamespace() +
                               ": is the master (roscore) still running?");
    }
    const std::string prefix = nh_.getNamespace() + "/";
    for (const std::string& full : names) {
      if (full.rfind(prefix, 0) == 0) out.push_back(full.substr(prefix.size()));
    }
    return out;
  }

 private:
  NodeHandle nh_;  // a copy: a NodeHandle is a cheap, shared handle
};

// The reader of the node whose private NodeHandle is `pnh` (see ParamReader for node and see).
template <class NodeHandle>
ParamReader rosParamReader(const NodeHandle& pnh, std::string node, std::string see = "") {
  return ParamReader(std::make_unique<NodeHandleParamSource<NodeHandle>>(pnh), std::move(node), std::move(see));
}

}  // namespace cemsac::common
