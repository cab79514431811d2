#include "mujoco_env_server/scene.hpp"

#include <stdexcept>

namespace cemsac::env {

const char* toString(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::kBox:
      return "box";
    case ShapeKind::kSphere:
      return "sphere";
    case ShapeKind::kCylinder:
      return "cylinder";
    case ShapeKind::kCapsule:
      return "capsule";
    case ShapeKind::kEllipsoid:
      return "ellipsoid";
    case ShapeKind::kPlane:
      return "plane";
  }
  return "?";
}

std::array<float, 4> colourOf(const mjModel* m, int g) {
  const float* own = m->geom_rgba + 4 * g;
  std::array<float, 4> c{own[0], own[1], own[2], own[3]};
  const int mat = m->geom_matid[g];
  const bool is_default = own[0] == 0.5f && own[1] == 0.5f && own[2] == 0.5f && own[3] == 1.0f;
  if (mat < 0 || !is_default) return c;
  for (int k = 0; k < 4; ++k) c[k] = m->mat_rgba[4 * mat + k];
  const int tex = m->mat_texid[mat];
  if (tex >= 0) {
    // MuJoCo 2.2 stores textures as RGB bytes; a cube or skybox texture holds six faces
    const long n = static_cast<long>(m->tex_width[tex]) * m->tex_height[tex];
    const mjtByte* px = m->tex_rgb + m->tex_adr[tex];
    double sum[3] = {0, 0, 0};
    for (long i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) sum[k] += px[3 * i + k];
    }
    if (n > 0) {
      for (int k = 0; k < 3; ++k) c[k] *= static_cast<float>(sum[k] / (255.0 * static_cast<double>(n)));
    }
  }
  return c;
}

Scene::Scene(const mjModel* m) : m_(m), d_(m ? makeData(m) : nullptr) {
  if (!m) throw std::invalid_argument("Scene: no model");
  names_.resize(m->nbody);
  for (int b = 1; b < m->nbody; ++b) {
    const char* n = mj_id2name(m, mjOBJ_BODY, b);
    names_[b] = (n && *n) ? n : "body" + std::to_string(b);
    bodies_.push_back(BodyFrame{b, m->body_parentid[b], names_[b]});
  }
  for (int g = 0; g < m->ngeom; ++g) {
    const char* n = mj_id2name(m, mjOBJ_GEOM, g);
    SceneGeom s;
    s.geom_id = g;
    s.body_id = m->geom_bodyid[g];
    s.name = (n && *n) ? n : "geom" + std::to_string(g);
    s.rgba = colourOf(m, g);
    // what MuJoCo's viewer shows by default: groups 0-2, and not fully transparent
    if (m->geom_group[g] >= 3 || s.rgba[3] <= 0.0f) continue;
    switch (m->geom_type[g]) {
      case mjGEOM_PLANE:
        s.kind = ShapeKind::kPlane;
        break;
      case mjGEOM_SPHERE:
        s.kind = ShapeKind::kSphere;
        break;
      case mjGEOM_CAPSULE:
        s.kind = ShapeKind::kCapsule;
        break;
      case mjGEOM_ELLIPSOID:
        s.kind = ShapeKind::kEllipsoid;
        break;
      case mjGEOM_CYLINDER:
        s.kind = ShapeKind::kCylinder;
        break;
      case mjGEOM_BOX:
        s.kind = ShapeKind::kBox;
        break;
      default:
        skipped_.push_back(s.name + " (geom type " + std::to_string(m->geom_type[g]) +
                           ": meshes and height fields are not shown)");
        continue;
    }
    for (int k = 0; k < 3; ++k) {
      s.local.pos[k] = m->geom_pos[3 * g + k];
      s.size[k] = m->geom_size[3 * g + k];
    }
    for (int k = 0; k < 4; ++k) s.local.quat[k] = m->geom_quat[4 * g + k];
    geoms_.push_back(s);
  }
  mj_kinematics(m_, d_.get());
}

const std::string& Scene::frameName(int body_id) const {
  if (body_id <= 0) return world_frame_;
  return names_.at(body_id);
}

void Scene::applyQpos(const double* qpos, bool for_rendering) {
  mjData* d = d_.get();
  mju_copy(d->qpos, qpos, m_->nq);
  mj_kinematics(m_, d);
  if (for_rendering) {
    mj_comPos(m_, d);
    mj_camlight(m_, d);
  }
}

Pose Scene::worldPose(int b) const {
  Pose p;
  for (int k = 0; k < 3; ++k) p.pos[k] = d_->xpos[3 * b + k];
  for (int k = 0; k < 4; ++k) p.quat[k] = d_->xquat[4 * b + k];
  return p;
}

Pose Scene::parentPose(int b) const {
  const int parent = m_->body_parentid[b];
  if (parent == 0) return worldPose(b);
  // child in parent: q = conj(qp) * qc, p = conj(qp) (xc - xp)
  const mjtNum* xp = d_->xpos + 3 * parent;
  const mjtNum* xc = d_->xpos + 3 * b;
  mjtNum qp_inv[4], q[4], diff[3], p[3];
  mju_negQuat(qp_inv, d_->xquat + 4 * parent);
  mju_mulQuat(q, qp_inv, d_->xquat + 4 * b);
  mju_sub3(diff, xc, xp);
  mju_rotVecQuat(p, diff, qp_inv);
  Pose out;
  for (int k = 0; k < 3; ++k) out.pos[k] = p[k];
  for (int k = 0; k < 4; ++k) out.quat[k] = q[k];
  return out;
}

}  // namespace cemsac::env
