// rostest of the env server's rviz view (view.test): the TF tree of a known qpos against
// MuJoCo's own forward kinematics (looked up through tf2_ros, as rviz does), the markers against
// the model's geoms, the throttle, other slots silent, and no view at all without ~view_slot.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <set>
#include <vector>

#include <cemsac_msgs/Reset.h>
#include <cemsac_msgs/SetState.h>
#include <cemsac_msgs/Step.h>

#include "mujoco_env_server/task.hpp"

using namespace cemsac::env;

namespace {

struct TfLog {
  std::mutex mu;
  std::vector<tf2_msgs::TFMessage> msgs;
  void on(const tf2_msgs::TFMessage::ConstPtr& m) {
    std::lock_guard<std::mutex> l(mu);
    msgs.push_back(*m);
  }
  size_t size() {
    std::lock_guard<std::mutex> l(mu);
    return msgs.size();
  }
};

TfLog* g_tf = nullptr;

template <class S>
S call(const std::string& name, S srv) {
  EXPECT_TRUE(ros::service::waitForService(name, ros::Duration(20))) << name;
  EXPECT_TRUE(ros::service::call(name, srv)) << name;
  return srv;
}

std::string frameOf(const mjModel* m, int body) {
  if (body == 0) return "world";
  const char* n = mj_id2name(m, mjOBJ_BODY, body);
  return (n && *n) ? n : "body" + std::to_string(body);
}

// waits until a TF message stamped after t arrived; returns it
bool waitTfAfter(const ros::Time& t, tf2_msgs::TFMessage& out, double timeout = 10) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::WallTime::now() < end) {
    {
      std::lock_guard<std::mutex> l(g_tf->mu);
      for (const auto& m : g_tf->msgs) {
        if (!m.transforms.empty() && m.transforms[0].header.stamp > t) {
          out = m;
          return true;
        }
      }
    }
    ros::WallDuration(0.01).sleep();
  }
  return false;
}

}  // namespace

TEST(View, TfTreeHasOneFramePerBodyAtMujocosPoses) {
  const LoadedTask task = loadTask("Ant-v3");
  const mjModel* m = task.model.get();
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  // a known qpos: the free joint moved and turned, every leg joint bent
  std::vector<double> qpos(m->qpos0, m->qpos0 + m->nq), qvel(m->nv, 0.0);
  qpos[0] = 1.5;
  qpos[1] = -0.7;
  qpos[2] = 0.9;
  const double a = 0.6;
  qpos[3] = std::cos(a / 2);
  qpos[4] = 0.3 * std::sin(a / 2);
  qpos[5] = 0.4 * std::sin(a / 2);
  qpos[6] = std::sqrt(1 - 0.25) * std::sin(a / 2);
  for (int i = 7; i < m->nq; ++i) qpos[i] = 0.1 * (i - 10);
  cemsac_msgs::SetState s;
  s.request.env_index = 0;
  s.request.qpos = qpos;
  s.request.qvel = qvel;
  const ros::Time before = ros::Time::now();
  ASSERT_TRUE(call("/env/set_state", s).response.success) << s.response.message;
  tf2_msgs::TFMessage tf;
  ASSERT_TRUE(waitTfAfter(before, tf)) << "no TF message after ~set_state";

  // one frame per body (world excluded), each under its parent body's frame
  std::set<std::string> children;
  for (const auto& t : tf.transforms) children.insert(t.child_frame_id);
  EXPECT_EQ(children.size(), static_cast<size_t>(m->nbody - 1));
  EXPECT_EQ(tf.transforms.size(), static_cast<size_t>(m->nbody - 1));
  DataPtr ref = makeData(m);
  mju_copy(ref->qpos, qpos.data(), m->nq);
  mj_forward(m, ref.get());
  const ros::Time stamp = tf.transforms[0].header.stamp;
  for (int b = 1; b < m->nbody; ++b) {
    const std::string name = frameOf(m, b);
    ASSERT_TRUE(children.count(name)) << "no frame for body " << name;
    for (const auto& t : tf.transforms) {
      if (t.child_frame_id == name) {
        EXPECT_EQ(t.header.frame_id, frameOf(m, m->body_parentid[b])) << name;
      }
    }
    std::string err;
    ASSERT_TRUE(buffer.canTransform("world", name, stamp, ros::Duration(5), &err)) << name << ": " << err;
    const auto w = buffer.lookupTransform("world", name, stamp);
    EXPECT_NEAR(w.transform.translation.x, ref->xpos[3 * b + 0], 1e-9) << name;
    EXPECT_NEAR(w.transform.translation.y, ref->xpos[3 * b + 1], 1e-9) << name;
    EXPECT_NEAR(w.transform.translation.z, ref->xpos[3 * b + 2], 1e-9) << name;
    const double dot = w.transform.rotation.w * ref->xquat[4 * b] + w.transform.rotation.x * ref->xquat[4 * b + 1] +
                       w.transform.rotation.y * ref->xquat[4 * b + 2] + w.transform.rotation.z * ref->xquat[4 * b + 3];
    EXPECT_NEAR(std::abs(dot), 1.0, 1e-9) << name;
  }
  // negative control: the torso is where the known qpos put it, not at the model's rest pose
  EXPECT_NEAR(buffer.lookupTransform("world", "torso", stamp).transform.translation.x, 1.5, 1e-9);
}

TEST(View, MarkersAreTheModelsGeoms) {
  const LoadedTask task = loadTask("Ant-v3");
  const mjModel* m = task.model.get();
  ros::NodeHandle nh;
  std::atomic<bool> got{false};
  visualization_msgs::MarkerArray markers;
  ros::Subscriber sub = nh.subscribe<visualization_msgs::MarkerArray>(
      "/env/view_markers", 1, [&](const visualization_msgs::MarkerArray::ConstPtr& a) {
        markers = *a;
        got = true;
      });
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(10);
  while (!got && ros::WallTime::now() < end) ros::WallDuration(0.01).sleep();
  ASSERT_TRUE(got) << "no latched markers on /env/view_markers";

  // the expected markers, derived here from the model: a capsule is a cylinder and two spheres
  using M = visualization_msgs::Marker;
  size_t k = 0;
  int capsules = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    const double* sz = m->geom_size + 3 * g;
    const std::string frame = frameOf(m, m->geom_bodyid[g]);
    auto expect = [&](int type, double sx, double sy, double sz_, const char* what) {
      ASSERT_LT(k, markers.markers.size()) << "too few markers";
      const M& mk = markers.markers[k++];
      EXPECT_EQ(mk.type, type) << "geom " << g << " " << what;
      EXPECT_NEAR(mk.scale.x, sx, 1e-12) << "geom " << g << " " << what;
      EXPECT_NEAR(mk.scale.y, sy, 1e-12) << "geom " << g << " " << what;
      EXPECT_NEAR(mk.scale.z, sz_, 1e-12) << "geom " << g << " " << what;
      EXPECT_EQ(mk.header.frame_id, frame) << "geom " << g;
      EXPECT_TRUE(mk.frame_locked);
    };
    switch (m->geom_type[g]) {
      case mjGEOM_CAPSULE: {
        ++capsules;
        const M& cyl = markers.markers.at(k);
        expect(M::CYLINDER, 2 * sz[0], 2 * sz[0], 2 * sz[1], "capsule body");
        // the cylinder is at the geom's pose in its body's frame
        EXPECT_NEAR(cyl.pose.position.x, m->geom_pos[3 * g], 1e-12);
        EXPECT_NEAR(cyl.pose.orientation.w, m->geom_quat[4 * g], 1e-12);
        expect(M::SPHERE, 2 * sz[0], 2 * sz[0], 2 * sz[0], "capsule end");
        expect(M::SPHERE, 2 * sz[0], 2 * sz[0], 2 * sz[0], "capsule end");
        // its colour is the geom's
        EXPECT_FLOAT_EQ(cyl.color.r, m->geom_rgba[4 * g]);
        EXPECT_FLOAT_EQ(cyl.color.g, m->geom_rgba[4 * g + 1]);
        break;
      }
      case mjGEOM_SPHERE:
        expect(M::SPHERE, 2 * sz[0], 2 * sz[0], 2 * sz[0], "sphere");
        break;
      case mjGEOM_PLANE:
        expect(M::CUBE, 2 * sz[0], 2 * sz[1], 0.002, "plane");
        break;
      default:
        ADD_FAILURE() << "Ant-v3 has an unexpected geom type " << m->geom_type[g];
    }
  }
  EXPECT_EQ(k, markers.markers.size()) << "markers beyond the model's geoms";
  EXPECT_GT(capsules, 8);  // the Ant's legs: the check above really ran over capsules
}

TEST(View, OnlyTheViewSlotAtTheThrottledRate) {
  const LoadedTask task = loadTask("Ant-v3");
  const double dt = task.model->opt.timestep * task.task->spec().frame_skip;
  std::vector<double> action(8, 0.2);
  for (int slot : {0, 1}) {
    cemsac_msgs::Reset r;
    r.request.env_index = slot;
    r.request.seed = 3;
    ASSERT_TRUE(call("/env/reset", r).response.success);
  }
  ros::WallDuration(0.3).sleep();
  // slot 1 is not viewed: its steps publish nothing
  size_t n0 = g_tf->size();
  for (int i = 0; i < 30; ++i) {
    cemsac_msgs::Step st;
    st.request.env_index = 1;
    st.request.action = action;
    ASSERT_TRUE(call("/env/step", st).response.success);
  }
  ros::WallDuration(0.3).sleep();
  EXPECT_EQ(g_tf->size(), n0) << "steps of slot 1 published TF";
  // slot 0 is: as fast as the service goes, at most the task's real-time rate (1/dt) of messages
  n0 = g_tf->size();
  const ros::WallTime start = ros::WallTime::now();
  int steps = 0;
  while ((ros::WallTime::now() - start).toSec() < 1.0 && steps < 400) {
    cemsac_msgs::Step st;
    st.request.env_index = 0;
    st.request.action = action;
    st = call("/env/step", st);
    if (!st.response.success) break;  // the episode ended
    ++steps;
  }
  const double elapsed = (ros::WallTime::now() - start).toSec();
  ros::WallDuration(0.3).sleep();
  const size_t published = g_tf->size() - n0;
  EXPECT_GE(published, 1u) << "steps of the view slot published nothing";
  EXPECT_LE(static_cast<double>(published), elapsed / dt + 2) << steps << " steps in " << elapsed << " s";
  EXPECT_LT(published, static_cast<size_t>(steps)) << "not throttled";
}

TEST(View, NoViewWithoutViewSlot) {
  // wait until the view server has connected to our /tf subscription (control for the check)
  XmlRpc::XmlRpcValue req, res, payload;
  req[0] = ros::this_node::getName();
  bool env_publishes = false, noview_publishes = false, noview_markers = false;
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(10);
  while (ros::WallTime::now() < end) {
    ASSERT_TRUE(ros::master::execute("getSystemState", req, res, payload, true));
    env_publishes = noview_publishes = noview_markers = false;
    for (int i = 0; i < payload[0].size(); ++i) {
      const std::string topic = payload[0][i][0];
      for (int j = 0; j < payload[0][i][1].size(); ++j) {
        const std::string node = payload[0][i][1][j];
        if (topic == "/tf" && node == "/env") env_publishes = true;
        if (topic == "/tf" && node == "/env_noview") noview_publishes = true;
        if (node == "/env_noview" && topic.find("view_markers") != std::string::npos) noview_markers = true;
      }
    }
    if (env_publishes) break;
    ros::WallDuration(0.1).sleep();
  }
  EXPECT_TRUE(env_publishes) << "/env (view_slot 0) does not publish /tf";
  EXPECT_FALSE(noview_publishes) << "/env_noview publishes /tf without ~view_slot";
  EXPECT_FALSE(noview_markers) << "/env_noview advertises markers without ~view_slot";
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_view_publisher");
  ros::NodeHandle nh;
  TfLog log;
  g_tf = &log;
  ros::Subscriber sub = nh.subscribe("/tf", 1000, &TfLog::on, &log);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  // the view publishes only while someone listens: wait until /env connected to us
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(20);
  while (sub.getNumPublishers() == 0 && ros::WallTime::now() < end) ros::WallDuration(0.05).sleep();
  const int rc = RUN_ALL_TESTS();
  spinner.stop();
  return rc;
}
