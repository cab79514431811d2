// The env server as a nodelet (mujoco_env_server/EnvServer): the same node as the env_server
// executable, with the same parameters, services and topics, loaded into a nodelet manager. It
// registers its in-process handle under its namespace, so that a trainer nodelet in the same
// manager calls it without a service round trip (docs/transport.md).
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include <cemsac_common/in_process.hpp>

#include "env_server_node.hpp"

namespace cemsac::env {

class EnvServerNodelet : public nodelet::Nodelet {
 public:
  ~EnvServerNodelet() override {
    if (node_) common::in_process::withdrawServer(name_, static_cast<cemsac_msgs::EnvServerHandle*>(node_.get()));
  }

 private:
  void onInit() override {
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    name_ = pnh.getNamespace();
    try {
      setWarningSink([](const std::string& msg) { ROS_WARN_THROTTLE(1.0, "%s", msg.c_str()); });
      const EnvServerConfig config = EnvServerConfig::fromParameters(pnh);
      auto node = std::make_shared<EnvServerNode>(pnh, config);
      // registered before the services appear: a client that sees them finds the handle too
      common::in_process::publishServer(name_, cemsac_msgs::EnvServerHandle::kKind,
                                        std::static_pointer_cast<cemsac_msgs::EnvServerHandle>(node));
      node_ = node;
      node_->advertise();
    } catch (const std::exception& e) {
      // a nodelet cannot end its manager by returning: say why, and ask the cemsac manager to end
      ROS_FATAL("env_server %s: %s", name_.c_str(), e.what());
      if (node_) common::in_process::withdrawServer(name_, static_cast<cemsac_msgs::EnvServerHandle*>(node_.get()));
      node_.reset();
      common::in_process::requestExit(1);
    }
  }

  std::string name_;
  std::shared_ptr<EnvServerNode> node_;
};

}  // namespace cemsac::env

PLUGINLIB_EXPORT_CLASS(cemsac::env::EnvServerNodelet, nodelet::Nodelet)
