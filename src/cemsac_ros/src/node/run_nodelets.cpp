// cemsac_trainer and cemsac_evaluate as nodelets (cemsac_ros/Trainer, cemsac_ros/Evaluate): the
// same nodes as the executables, with the same parameters, topics, bags and checkpoints, loaded
// into a nodelet manager. Beside an env server nodelet in the same manager they step the env
// in-process (~transport auto or in_process; docs/transport.md).
//
// A run happens on a thread of its own (a nodelet's onInit must return). A trainer stops at the
// next episode boundary, with its bag closed and its checkpoint kept, when the nodelet is unloaded
// (`nodelet load`'s client gets SIGINT) or when the cemsac nodelet manager gets SIGINT/SIGTERM;
// the run's exit status becomes the manager's (cemsac_nodelet_manager).
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <atomic>
#include <functional>
#include <string>
#include <thread>

#include <cemsac_common/in_process.hpp>

#include "evaluate_node.hpp"
#include "policy_node.hpp"
#include "trainer_node.hpp"

namespace cemsac::node {

class RunNodelet : public nodelet::Nodelet {
 public:
  ~RunNodelet() override {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

 protected:
  // Runs body on the run's thread, enrolled with the manager; body uses only this base's members
  // (the thread outlives the derived object's destructor until the join above).
  void start(const char* what, std::function<int()> body) {
    common::in_process::enrolRun(&stop_);
    thread_ = std::thread([this, what, body = std::move(body)] {
      int rc = 1;
      try {
        rc = body();
      } catch (const std::exception& e) {
        ROS_FATAL("%s: %s", what, e.what());
      }
      common::in_process::runEnded(&stop_, rc);
    });
  }

  std::atomic<bool> stop_{false};

 private:
  std::thread thread_;
};

class TrainerNodelet : public RunNodelet {
  void onInit() override {
    start("cemsac_trainer", [this] {
      TrainerNode node(getPrivateNodeHandle(), &stop_);
      return node.run();
    });
  }
};

class EvaluateNodelet : public RunNodelet {
  void onInit() override {
    start("cemsac_evaluate", [this] { return runEvaluation(getPrivateNodeHandle()); });
  }
};

// policy_node as a nodelet: beside a robot driver nodelet in the same manager, its observations
// and actions pass as shared pointers (no serialisation, no socket). It serves from the manager's
// callback threads; it is no run (nothing to wait for, no exit status).
class PolicyNodelet : public nodelet::Nodelet {
  void onInit() override { node_ = std::make_unique<PolicyNode>(getPrivateNodeHandle()); }
  std::unique_ptr<PolicyNode> node_;
};

}  // namespace cemsac::node

PLUGINLIB_EXPORT_CLASS(cemsac::node::PolicyNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(cemsac::node::TrainerNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(cemsac::node::EvaluateNodelet, nodelet::Nodelet)
