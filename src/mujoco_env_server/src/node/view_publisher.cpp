#include "view_publisher.hpp"

#include <cmath>
#include <stdexcept>

namespace cemsac::env {
namespace {

geometry_msgs::Pose toMsg(const Pose& p) {
  geometry_msgs::Pose m;
  m.position.x = p.pos[0];
  m.position.y = p.pos[1];
  m.position.z = p.pos[2];
  m.orientation.w = p.quat[0];
  m.orientation.x = p.quat[1];
  m.orientation.y = p.quat[2];
  m.orientation.z = p.quat[3];
  return m;
}

// The pose `local` moved by `offset` along its own z axis.
Pose alongZ(const Pose& local, double offset) {
  mjtNum z[3] = {0, 0, offset}, d[3];
  mju_rotVecQuat(d, z, local.quat.data());
  Pose p = local;
  for (int k = 0; k < 3; ++k) p.pos[k] += d[k];
  return p;
}

}  // namespace

ViewConfig ViewConfig::read(common::ParamReader& params, int num_envs) {
  ViewConfig c;
  const std::string slots = "this server has " + std::to_string(num_envs) + " slot(s)";
  if (auto n = params.integer("view_slot", "the env slot to show in rviz, or -1 for none: for example _view_slot:=0",
                              -1, num_envs - 1, "-1 = no view; " + slots)) {
    c.slot = static_cast<int>(*n);
  }
  if (auto r = params.real("view_rate", "TF messages per second at most; 0 = the task's real time, 1/dt")) {
    c.rate = common::checkAtLeast("view_rate", *r, 0.0, "0 = the task's real time");
  }
  return c;
}

visualization_msgs::MarkerArray makeMarkers(const Scene& scene) {
  visualization_msgs::MarkerArray out;
  int id = 0;
  auto add = [&](const SceneGeom& g, int type, const Pose& pose, double sx, double sy, double sz) {
    visualization_msgs::Marker mk;
    mk.header.frame_id = scene.frameName(g.body_id);
    mk.header.stamp = ros::Time();  // the latest transform
    mk.ns = "geoms";
    mk.id = id++;
    mk.type = type;
    mk.action = visualization_msgs::Marker::ADD;
    mk.pose = toMsg(pose);
    mk.scale.x = sx;
    mk.scale.y = sy;
    mk.scale.z = sz;
    mk.color.r = g.rgba[0];
    mk.color.g = g.rgba[1];
    mk.color.b = g.rgba[2];
    mk.color.a = g.rgba[3];
    mk.frame_locked = true;
    mk.text = g.name;  // not drawn for shapes; names the geom for tools and tests
    out.markers.push_back(mk);
  };
  using M = visualization_msgs::Marker;
  for (const SceneGeom& g : scene.geoms()) {
    const auto& s = g.size;
    switch (g.kind) {
      case ShapeKind::kBox:
        add(g, M::CUBE, g.local, 2 * s[0], 2 * s[1], 2 * s[2]);
        break;
      case ShapeKind::kSphere:
        add(g, M::SPHERE, g.local, 2 * s[0], 2 * s[0], 2 * s[0]);
        break;
      case ShapeKind::kEllipsoid:
        add(g, M::SPHERE, g.local, 2 * s[0], 2 * s[1], 2 * s[2]);
        break;
      case ShapeKind::kCylinder:
        add(g, M::CYLINDER, g.local, 2 * s[0], 2 * s[0], 2 * s[1]);
        break;
      case ShapeKind::kCapsule:
        add(g, M::CYLINDER, g.local, 2 * s[0], 2 * s[0], 2 * s[1]);
        add(g, M::SPHERE, alongZ(g.local, s[1]), 2 * s[0], 2 * s[0], 2 * s[0]);
        add(g, M::SPHERE, alongZ(g.local, -s[1]), 2 * s[0], 2 * s[0], 2 * s[0]);
        break;
      case ShapeKind::kPlane: {
        const double thick = 0.002;
        const double hx = s[0] > 0 ? s[0] : 50.0, hy = s[1] > 0 ? s[1] : 50.0;
        add(g, M::CUBE, alongZ(g.local, -thick / 2), 2 * hx, 2 * hy, thick);
        break;
      }
    }
  }
  return out;
}

ViewPublisher::ViewPublisher(ros::NodeHandle& nh, const mjModel* model, const std::string& markers_topic, double rate,
                             const std::string& world_frame)
    : scene_(model), period_(rate > 0 ? 1.0 / rate : 0.0) {
  scene_.setWorldFrame(world_frame);
  for (const std::string& s : scene_.skipped()) ROS_WARN("view: geom %s", s.c_str());
  tf_.transforms.resize(scene_.bodies().size());
  for (size_t i = 0; i < scene_.bodies().size(); ++i) {
    const BodyFrame& b = scene_.bodies()[i];
    tf_.transforms[i].header.frame_id = scene_.frameName(b.parent);
    tf_.transforms[i].child_frame_id = b.name;
  }
  tf_pub_ = nh.advertise<tf2_msgs::TFMessage>("/tf", 100);
  markers_pub_ = nh.advertise<visualization_msgs::MarkerArray>(markers_topic, 1, /*latch=*/true);
  markers_ = makeMarkers(scene_);
  markers_pub_.publish(markers_);
}

bool ViewPublisher::publish(const double* qpos, const ros::Time& stamp) {
  if (period_ > 0) {
    const ros::WallTime now = ros::WallTime::now();
    if (!last_.isZero() && (now - last_).toSec() < period_) return false;
  }
  return publishNow(qpos, stamp);
}

bool ViewPublisher::publishNow(const double* qpos, const ros::Time& stamp) {
  if (tf_pub_.getNumSubscribers() == 0) return false;  // nobody looks: not even the kinematics
  last_ = ros::WallTime::now();
  scene_.applyQpos(qpos);
  for (size_t i = 0; i < scene_.bodies().size(); ++i) {
    const Pose p = scene_.parentPose(scene_.bodies()[i].id);
    geometry_msgs::TransformStamped& t = tf_.transforms[i];
    t.header.stamp = stamp;
    t.transform.translation.x = p.pos[0];
    t.transform.translation.y = p.pos[1];
    t.transform.translation.z = p.pos[2];
    t.transform.rotation.w = p.quat[0];
    t.transform.rotation.x = p.quat[1];
    t.transform.rotation.y = p.quat[2];
    t.transform.rotation.z = p.quat[3];
  }
  tf_pub_.publish(tf_);
  // the markers again, after the transforms they need (see the header)
  if (last_markers_.isZero() || (last_ - last_markers_).toSec() >= 2.0) {
    markers_pub_.publish(markers_);
    last_markers_ = last_;
  }
  ++published_;
  return true;
}

std::unique_ptr<SlotView> SlotView::create(ros::NodeHandle& pnh, const ViewConfig& config, const EnvSlot& env) {
  if (!config.enabled()) return nullptr;
  return std::unique_ptr<SlotView>(new SlotView(pnh, config, env));
}

SlotView::SlotView(ros::NodeHandle& pnh, const ViewConfig& config, const EnvSlot& env)
    : slot_(config.slot),
      view_(pnh, env.model(), "view_markers", config.rate > 0 ? config.rate : 1.0 / env.dt(), config.world_frame) {
  ROS_INFO("env_server: publishing slot %d to rviz: TF of %zu bodies on /tf at most %g Hz, %zu geoms on %s", slot_,
           view_.scene().bodies().size(), config.rate > 0 ? config.rate : 1.0 / env.dt(), view_.scene().geoms().size(),
           pnh.resolveName("view_markers").c_str());
}

}  // namespace cemsac::env
