// The env server as a nodelet (mujoco_env_server/EnvServer): the same node as the env_server
// executable, with the same parameters, services and topics, loaded into a nodelet manager. It
// registers its in-process handle under its namespace, so that a trainer nodelet in the same
// manager calls it without a service round trip (docs/transport.md).
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include <cemsac_common/in_process.hpp>

#include "env_server_node.hpp"
#include "handle_gate.hpp"

namespace cemsac::env {

class EnvServerNodelet : public nodelet::Nodelet {
 public:
  // Unloading: no new in-process calls, wait for those in flight, then the node goes while the
  // nodelet's callback queues that its services and publishers use still exist (handle_gate.hpp).
  ~EnvServerNodelet() override { close(); }

 private:
  void onInit() override {
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    name_ = pnh.getNamespace();
    try {
      setWarningSink([](const std::string& msg) { ROS_WARN_THROTTLE(1.0, "%s", msg.c_str()); });
      const EnvServerConfig config = EnvServerConfig::fromParameters(pnh);
      node_ = std::make_unique<EnvServerNode>(pnh, config);
      gate_ = std::make_shared<HandleGate>(node_.get());
      // registered before the services appear: a client that sees them finds the handle too
      common::in_process::publishServer(name_, cemsac_msgs::EnvServerHandle::kKind,
                                        std::static_pointer_cast<cemsac_msgs::EnvServerHandle>(gate_));
      node_->advertise();
    } catch (const std::exception& e) {
      // a nodelet cannot end its manager by returning: say why, and ask the cemsac manager to end
      ROS_FATAL("env_server %s: %s", name_.c_str(), e.what());
      close();
      common::in_process::requestExit(1);
    }
  }

  void close() {
    if (gate_) {
      common::in_process::withdrawServer(name_, static_cast<cemsac_msgs::EnvServerHandle*>(gate_.get()));
      gate_->close();
      gate_.reset();  // a client may still hold it: it answers false from now on
    }
    node_.reset();
  }

  std::string name_;
  std::unique_ptr<EnvServerNode> node_;  // owned here only: it must end before this nodelet
  std::shared_ptr<HandleGate> gate_;
};

}  // namespace cemsac::env

PLUGINLIB_EXPORT_CLASS(cemsac::env::EnvServerNodelet, nodelet::Nodelet)
