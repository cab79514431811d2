// The ROS source of the reader with XmlRpc's real value type (no master): every XmlRpc type is
// copied into a ParamValue, and a node's private keys are those under its namespace. A stand-in
// NodeHandle holds the master's parameters; the nodes' rostests run the same code on a real one.
#include <gtest/gtest.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <map>
#include <string>
#include <vector>

#include "cemsac_common/ros_param_source.hpp"

namespace {

using cemsac::common::ParamValue;
using XmlRpc::XmlRpcValue;

using Master = std::map<std::string, XmlRpcValue>;

// The parts of ros::NodeHandle the source uses, over the master's parameters (a handle to them:
// copies of it see the same master, as copies of a NodeHandle do).
struct FakeNodeHandle {
  std::string ns;  // as NodeHandle::getNamespace() gives it: "/node"
  Master* master = nullptr;
  bool reachable = true;

  const std::string& getNamespace() const { return ns; }
  bool getParam(const std::string& key, XmlRpcValue& v) const {
    auto it = master->find(ns + "/" + key);
    if (it == master->end()) return false;
    v = it->second;
    return true;
  }
  bool getParamNames(std::vector<std::string>& names) const {
    if (!reachable) return false;
    for (const auto& [name, value] : *master) names.push_back(name);
    return true;
  }
};

}  // namespace

TEST(RosParamSource, CopiesEveryXmlRpcType) {
  using cemsac::common::toParamValue;
  EXPECT_EQ(toParamValue(XmlRpcValue(true)).type, ParamValue::Type::kBoolean);
  EXPECT_TRUE(toParamValue(XmlRpcValue(true)).boolean);
  EXPECT_EQ(toParamValue(XmlRpcValue(-3)).integer, -3);
  EXPECT_EQ(toParamValue(XmlRpcValue(2.5)).real, 2.5);
  EXPECT_EQ(toParamValue(XmlRpcValue(std::string("abc"))).text, "abc");

  XmlRpcValue list;
  list[0] = 256;
  list[1] = std::string("x");
  const ParamValue l = toParamValue(list);
  ASSERT_EQ(l.type, ParamValue::Type::kList);
  ASSERT_EQ(l.items.size(), 2u);
  EXPECT_EQ(l.items[0].integer, 256);
  EXPECT_EQ(l.items[1].text, "x");

  XmlRpcValue dict;
  dict["a"] = 1.5;
  const ParamValue d = toParamValue(dict);
  ASSERT_EQ(d.type, ParamValue::Type::kDictionary);
  ASSERT_EQ(d.members.size(), 1u);
  EXPECT_EQ(d.members[0].first, "a");
  EXPECT_EQ(d.members[0].second.real, 1.5);

  EXPECT_EQ(toParamValue(XmlRpcValue()).type, ParamValue::Type::kOther);
}

TEST(RosParamSource, ReadsTheNodesPrivateParametersOnly) {
  Master master;
  FakeNodeHandle nh{"/env", &master};
  master["/env/num_envs"] = std::string("abc");
  master["/env/seed"] = 5;
  master["/env_other/num_env"] = 1;  // another node whose name starts alike
  master["/cemsac/launch_arguments"] = std::string("");
  cemsac::common::ParamReader r = cemsac::common::rosParamReader(nh, "env_server", "README");
  EXPECT_EQ(*r.integer("seed", "doc"), 5);
  EXPECT_FALSE(r.integer("threads", "doc"));
  try {
    r.integer("num_envs", "1..1024");
    FAIL() << "a string was read as an integer";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "parameter ~num_envs is a string ('abc') but must be an integer (1..1024)");
  }
  EXPECT_NO_THROW(r.rejectUnknown());

  // a typo beside the right key, and a nested key under no key the node reads
  master["/env/num_envs"] = 2;
  master["/env/num_env"] = 4;
  master["/env/view/slot"] = 0;
  cemsac::common::ParamReader r2 = cemsac::common::rosParamReader(nh, "env_server");
  EXPECT_EQ(*r2.integer("num_envs", "doc", 1, 1024), 2);
  try {
    r2.rejectUnknown();
    FAIL() << "~num_env was not refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "unknown parameter ~num_env (did you mean ~num_envs?): env_server reads ~num_envs");
  }
  master.erase("/env/num_env");
  master.erase("/env/seed");
  try {
    r2.rejectUnknown();
    FAIL() << "~view/slot was not refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "unknown parameter ~view/slot: env_server reads ~num_envs");
  }
}

TEST(RosParamSource, AMasterThatCannotListItsParametersIsAnError) {
  Master master;
  FakeNodeHandle nh{"/env", &master, false};
  cemsac::common::ParamReader r = cemsac::common::rosParamReader(nh, "env_server");
  EXPECT_THROW(r.rejectUnknown(), std::runtime_error);
}
