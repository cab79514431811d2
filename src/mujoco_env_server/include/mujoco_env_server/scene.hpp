// What a viewer needs of a task's model, without ROS and without rendering: one frame per
// MuJoCo body (its parent, its pose from forward kinematics of a qpos) and the visible geoms as
// simple shapes in their body's frame, with the colour MuJoCo would draw them in.
//
// The viewers (the env server's TF and markers, the bag replay node, the video renderer) all
// place the robot from qpos alone, through this class, on a private mjData: the env's own data
// is never touched (its derived quantities stay as mj_step left them, as the benchmark reads
// them), and a recorded qpos gives exactly the poses the live view showed for it.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <string>
#include <vector>

#include "mujoco_env_server/mujoco_runtime.hpp"

namespace cemsac::env {

enum class ShapeKind { kBox, kSphere, kCylinder, kCapsule, kEllipsoid, kPlane };
// "box", "sphere", "cylinder", "capsule", "ellipsoid", "plane".
const char* toString(ShapeKind kind);

// A rigid placement: position and unit quaternion (w, x, y, z), MuJoCo's convention.
struct Pose {
  std::array<double, 3> pos{0, 0, 0};
  std::array<double, 4> quat{1, 0, 0, 0};
};

// One body's frame: its name (the model's, or "body<ID>" for an unnamed body) and its parent's
// body id (0 = the world).
struct BodyFrame {
  int id = 0;
  int parent = 0;
  std::string name;
};

// One visible geom, in the frame of the body it belongs to (body 0: the world).
struct SceneGeom {
  int geom_id = 0;
  int body_id = 0;
  std::string name;  // the model's, or "geom<ID>"
  ShapeKind kind = ShapeKind::kBox;
  Pose local;                             // the geom's pose in its body's frame (model constants)
  std::array<double, 3> size{0, 0, 0};    // MuJoCo's geom_size: half sizes, radius, half length
  std::array<float, 4> rgba{0, 0, 0, 1};  // geom_rgba, or its material's colour (see colourOf)
};

class Scene {
 public:
  // The model must outlive the scene. Geoms that MuJoCo does not draw by default (groups 3 and
  // above, alpha 0) are left out; so are meshes and height fields, which these tasks do not
  // have (listed in skipped()).
  explicit Scene(const mjModel* m);

  const mjModel* model() const { return m_; }
  // Bodies 1..nbody-1, in body id order (a parent always comes before its children).
  const std::vector<BodyFrame>& bodies() const { return bodies_; }
  const std::vector<SceneGeom>& geoms() const { return geoms_; }
  const std::vector<std::string>& skipped() const { return skipped_; }
  // The frame name of a body id (0: world_frame).
  const std::string& frameName(int body_id) const;
  void setWorldFrame(const std::string& name) { world_frame_ = name; }

  // Forward kinematics of qpos (nq values) on the scene's own data: body poses (mj_kinematics);
  // for_rendering also computes what the renderer reads besides (centres of mass for a tracking
  // camera, camera and light poses). No allocation.
  void applyQpos(const double* qpos, bool for_rendering = false);
  // After applyQpos: body b's pose in the world frame (MuJoCo's xpos, xquat).
  Pose worldPose(int body_id) const;
  // After applyQpos: body b's pose in its parent's frame (what TF publishes).
  Pose parentPose(int body_id) const;
  const mjData* data() const { return d_.get(); }

 private:
  const mjModel* m_;
  DataPtr d_;
  std::vector<BodyFrame> bodies_;
  std::vector<SceneGeom> geoms_;
  std::vector<std::string> skipped_;
  std::vector<std::string> names_;  // frame name per body id (index 0 unused: world_frame_)
  std::string world_frame_ = "world";
};

// The colour MuJoCo draws geom g in: geom_rgba, unless the geom has a material and its rgba is
// MuJoCo's default (0.5 0.5 0.5 1), in which case the material's rgba; a textured material is
// tinted by its texture's mean colour (a checker floor becomes its average grey).
std::array<float, 4> colourOf(const mjModel* m, int g);

}  // namespace cemsac::env
