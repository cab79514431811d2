// Task files: the YAML reader (with the line of every key, for messages), the model-free
// validation, the bind-time checks against the compiled model, and the task they describe.
#include "mujoco_env_server/task_file.hpp"

#include <yaml-cpp/yaml.h>

#include <sys/stat.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <memory>
#include <vector>

namespace cemsac::env {
namespace {

// ---------------------------------------------------------------------------------------------
// the vocabulary: the keys each mapping accepts

const std::vector<std::string> kTopKeys = {"id",          "model",  "frame_skip", "max_episode_steps",
                                           "reset_noise", "reward", "observation"};
const std::vector<std::string> kNoiseKeys = {"distribution", "scale"};
const std::vector<std::string> kRewardKeys = {"forward", "healthy", "ctrl_cost", "contact_cost"};
const std::vector<std::string> kForwardKeys = {"body", "axis", "weight", "position"};
const std::vector<std::string> kHealthyKeys = {"body",        "reward",      "terminate",   "z_range",   "z_position",
                                               "angle_range", "angle_joint", "state_range", "state_skip"};
const std::vector<std::string> kCtrlKeys = {"weight"};
const std::vector<std::string> kContactKeys = {"weight", "clip", "max"};
const std::vector<std::string> kObservationKeys = {"qpos_skip", "qvel_clip", "cfrc_ext", "cfrc_ext_clip"};

std::string shortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::string directoryOf(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

std::string stem(const std::string& path) {
  const size_t slash = path.rfind('/');
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const size_t dot = name.rfind('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}

// ---------------------------------------------------------------------------------------------
// the reader: typed values with the key and line in every message

class Reader {
 public:
  explicit Reader(TaskFile& file) : f_(file) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw TaskFileError(f_.where(key) + what);
  }

  // Checks that `node` is a mapping, records the line of each key and rejects unknown ones.
  void mapping(const YAML::Node& node, const std::string& key, const std::vector<std::string>& allowed) {
    const std::string prefix = key.empty() ? "" : key + ".";
    if (!node.IsMap()) {
      fail(key.empty() ? "(top level)" : key,
           "must be a mapping (KEY: VALUE lines" + std::string(allowed.empty() ? "" : ": " + joined(allowed)) + ")");
    }
    std::vector<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string name = it->first.IsScalar() ? it->first.Scalar() : "?";
      // (a key written twice: yaml-cpp would keep one of them silently)
      if (std::find(seen.begin(), seen.end(), name) != seen.end()) {
        throw TaskFileError(f_.where(prefix + name) + "appears twice (the second at line " +
                            std::to_string(it->first.Mark().line + 1) + "): keep one");
      }
      seen.push_back(name);
      f_.lines[prefix + name] = it->first.Mark().line + 1;
      if (std::find(allowed.begin(), allowed.end(), name) != allowed.end()) continue;
      std::string nearest;
      size_t best = 3;  // suggest only close names
      for (const auto& a : allowed) {
        const size_t dist = editDistance(name, a);
        if (dist < best) best = dist, nearest = a;
      }
      fail(prefix + name, "unknown key" + (nearest.empty() ? "" : " (did you mean " + prefix + nearest + "?)") +
                              "; valid keys here: " + joined(allowed) + " (docs/task_files.md)");
    }
  }

  // A scalar read as T, or a message naming the key and what it must be (`requirement`).
  template <class T>
  T scalar(const YAML::Node& node, const std::string& key, const char* requirement) const {
    if (node.IsScalar()) {
      try {
        return node.as<T>();
      } catch (const YAML::BadConversion&) {
      }
    }
    fail(key, std::string("must be ") + requirement + " (got " + describe(node) + ")");
  }

  double number(const YAML::Node& node, const std::string& key) const { return scalar<double>(node, key, "a number"); }
  int integer(const YAML::Node& node, const std::string& key) const { return scalar<int>(node, key, "an integer"); }
  bool flag(const YAML::Node& node, const std::string& key) const { return scalar<bool>(node, key, "true or false"); }

  std::string text(const YAML::Node& node, const std::string& key) const {
    if (node.IsScalar() && !node.Scalar().empty()) return node.Scalar();
    fail(key, "must be a non-empty string (got " + describe(node) + ")");
  }

  // [lo, hi] with lo < hi; either may be .inf / -.inf.
  Range range(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence() || node.size() != 2) {
      fail(key, "must be a range [lo, hi] of two numbers with lo < hi (-.inf/.inf for no bound; got " + describe(node) +
                    ")");
    }
    Range r{number(node[0], key), number(node[1], key)};
    if (std::isnan(r.lo) || std::isnan(r.hi) || !(r.lo < r.hi)) {
      fail(key, "is the range [" + shortNumber(r.lo) + ", " + shortNumber(r.hi) +
                    "] but must have lo < hi (an open interval: lo < value < hi)");
    }
    return r;
  }

  int axis(const YAML::Node& node, const std::string& key) const {
    const std::string a = text(node, key);
    if (a == "x") return 0;
    if (a == "y") return 1;
    if (a == "z") return 2;
    fail(key, "must be x, y or z (got '" + a + "')");
  }

  PositionSource position(const YAML::Node& node, const std::string& key) const {
    const std::string p = text(node, key);
    if (p == "joint") return PositionSource::kJoint;
    if (p == "frame") return PositionSource::kFrame;
    if (p == "com") return PositionSource::kCom;
    fail(key,
         "must be joint (the qpos of the body's free or slide joint), frame (its xpos) or com (its subtree's "
         "mass centre); got '" +
             p + "'");
  }

 private:
  static std::string describe(const YAML::Node& node) {
    if (node.IsScalar()) return "'" + node.Scalar() + "'";
    if (node.IsSequence()) return "a list of " + std::to_string(node.size());
    if (node.IsMap()) return "a mapping";
    return "nothing";
  }

  TaskFile& f_;
};

// One mapping of the file (checked by Reader::mapping() when made) with its key path, so that
// reading a key names it once: the node, the full key of messages and the field come from it.
class Section {
 public:
  Section(Reader& r, const YAML::Node& node, std::string key, const std::vector<std::string>& allowed)
      : r_(r), node_(node), key_(std::move(key)) {
    r_.mapping(node_, key_, allowed);
  }

  YAML::Node operator[](const char* name) const { return node_[name]; }
  std::string key(const char* name) const { return key_.empty() ? name : key_ + "." + name; }
  [[noreturn]] void fail(const char* name, const std::string& what) const { r_.fail(key(name), what); }

  // field = read(value of `name`) when the key is there; left as it is otherwise.
  template <class T, class Read>
  void optional(const char* name, T& field, Read read) const {
    if (const YAML::Node n = node_[name]) field = (r_.*read)(n, key(name));
  }
  // read(value of `name`); fails with `missing` (what the key is for) when it is not there.
  template <class Read>
  auto required(const char* name, Read read, const std::string& missing) const {
    if (!node_[name]) r_.fail(key(name), missing);
    return (r_.*read)(node_[name], key(name));
  }

  // The sub-mapping `name`, when it is there: its keys checked against `allowed`, then
  // fill(its section, field) reads them into `field` over the defaults it holds.
  template <class T, class Fill>
  void mapping(const char* name, const std::vector<std::string>& allowed, T& field, Fill fill) const {
    if (const YAML::Node n = node_[name]) fill(Section(r_, n, key(name), allowed), field);
  }
  // The same for a part that is there only when the file has it: field becomes a T (from T's
  // defaults) when the file has the mapping.
  template <class T, class Fill>
  void mapping(const char* name, const std::vector<std::string>& allowed, std::optional<T>& field, Fill fill) const {
    if (const YAML::Node n = node_[name]) {
      T value;
      fill(Section(r_, n, key(name), allowed), value);
      field = value;
    }
  }

 private:
  Reader& r_;
  const YAML::Node node_;
  const std::string key_;
};

// ---------------------------------------------------------------------------------------------
// the bound task

// A position along one axis, resolved against the model at bind time.
struct PositionReader {
  PositionSource source = PositionSource::kJoint;
  int axis = 0;
  int qpos_adr = -1;         // kJoint
  int body = -1;             // kFrame
  std::vector<int> subtree;  // kCom: the bodies of the subtree, in id order

  double read(const mjModel* m, const mjData* d) const {
    switch (source) {
      case PositionSource::kJoint:
        return d->qpos[qpos_adr];
      case PositionSource::kFrame:
        return d->xpos[3 * body + axis];
      case PositionSource::kCom: {
        double mass = 0.0, moment = 0.0;
        for (int b : subtree) {
          mass += m->body_mass[b];
          moment += m->body_mass[b] * d->xipos[3 * b + axis];
        }
        return moment / mass;
      }
    }
    return 0.0;
  }
};

double clip(double x, double lo, double hi) { return std::min(std::max(x, lo), hi); }

// The task a file describes. Info holds the components in the built-in tasks' order (forward,
// ctrl, contact, survive, then x_position and x_velocity); the reward adds them in the built-in
// tasks' order (forward + survive - ctrl - contact), so that equal components give equal bits.
class FileTask : public Task {
 public:
  FileTask(TaskSpec spec, std::vector<std::string> keys, const TaskFile& file, std::optional<PositionReader> forward,
           std::optional<PositionReader> z, int angle_adr)
      : Task(std::move(spec), std::move(keys)),
        f_(file),
        forward_(std::move(forward)),
        z_(std::move(z)),
        angle_adr_(angle_adr) {}

  double trackedPosition(const mjModel* m, const mjData* d) const override {
    return forward_ ? forward_->read(m, d) : 0.0;
  }

  void observe(const mjModel* m, const mjData* d, double* obs) const override {
    const ObservationLayout& o = f_.observation;
    obs = std::copy(d->qpos + o.qpos_skip, d->qpos + m->nq, obs);
    if (o.qvel_clip) {
      for (int i = 0; i < m->nv; ++i) *obs++ = clip(d->qvel[i], -*o.qvel_clip, *o.qvel_clip);
    } else {
      obs = std::copy(d->qvel, d->qvel + m->nv, obs);
    }
    if (o.cfrc_ext) {
      const int n = 6 * m->nbody;
      if (o.cfrc_ext_clip) {
        for (int i = 0; i < n; ++i) *obs++ = clip(d->cfrc_ext[i], o.cfrc_ext_clip->lo, o.cfrc_ext_clip->hi);
      } else {
        std::copy(d->cfrc_ext, d->cfrc_ext + n, obs);
      }
    }
  }

  RewardAndTermination evaluate(const mjModel* m, const mjData* d, double x_before, const double* action,
                                double* info) const override {
    double* out = info;
    double x_after = 0.0, x_velocity = 0.0;
    if (forward_) {
      x_after = forward_->read(m, d);
      x_velocity = (x_after - x_before) / dt(m);
      const double forward = f_.forward->weight * x_velocity;
      *out++ = forward;
    }
    bool healthy = true;
    if (f_.healthy) healthy = isHealthy(m, d);
    if (f_.ctrl_cost) {
      double s = 0.0;
      for (int i = 0; i < m->nu; ++i) s += action[i] * action[i];
      *out++ = -(f_.ctrl_cost->weight * s);
    }
    if (f_.contact_cost) {
      const ContactCost& c = *f_.contact_cost;
      double s = 0.0;
      for (int i = 0; i < 6 * m->nbody; ++i) {
        const double v = c.clip ? clip(d->cfrc_ext[i], c.clip->lo, c.clip->hi) : d->cfrc_ext[i];
        s += v * v;
      }
      *out++ = -std::min(c.weight * s, c.max);
    }
    if (f_.healthy) {
      // gym: float(is_healthy or terminate_when_unhealthy) * healthy_reward
      const double survive = (healthy || f_.healthy->terminate) ? f_.healthy->reward : 0.0;
      *out++ = survive;
    }
    const double reward = total(info);
    if (forward_) {
      *out++ = x_after;
      *out++ = x_velocity;
    }
    return {reward, f_.healthy && f_.healthy->terminate && !healthy};
  }

 private:
  // forward + survive - ctrl_cost - contact_cost, from the info values, present terms only
  double total(const double* info) const {
    const double* p = info;
    const double forward = forward_ ? *p++ : 0.0;
    const double ctrl = f_.ctrl_cost ? -*p++ : 0.0;
    const double contact = f_.contact_cost ? -*p++ : 0.0;
    const double survive = f_.healthy ? *p++ : 0.0;
    double r = 0.0;
    bool any = false;
    if (forward_) r = forward, any = true;
    if (f_.healthy) r = any ? r + survive : survive, any = true;
    if (f_.ctrl_cost) r = any ? r - ctrl : -ctrl, any = true;
    if (f_.contact_cost) r = any ? r - contact : -contact;
    return r;
  }

  bool isHealthy(const mjModel* m, const mjData* d) const {
    const HealthyReward& h = *f_.healthy;
    if (h.state_range) {
      const int nq = m->nq;
      for (int i = h.state_skip; i < nq + m->nv; ++i) {
        const double v = i < nq ? d->qpos[i] : d->qvel[i - nq];
        if (!h.state_range->contains(v)) return false;
      }
    }
    if (z_ && !h.z_range->contains(z_->read(m, d))) return false;
    if (angle_adr_ >= 0 && !h.angle_range->contains(d->qpos[angle_adr_])) return false;
    return true;
  }

  TaskFile f_;
  std::optional<PositionReader> forward_, z_;
  int angle_adr_ = -1;
};

// ---------------------------------------------------------------------------------------------
// binding: names and kinds against the compiled model

class Binder {
 public:
  Binder(const TaskFile& f, const mjModel* m) : f_(f), m_(m) {}

  int body(const std::string& name, const std::string& key) const {
    const int id = mj_name2id(m_, mjOBJ_BODY, name.c_str());
    if (id < 0) {
      std::vector<std::string> names;
      for (int b = 0; b < m_->nbody; ++b)
        names.push_back(mj_id2name(m_, mjOBJ_BODY, b) ? mj_id2name(m_, mjOBJ_BODY, b) : "");
      throw TaskFileError(f_.where(key) + "the model " + f_.model + " has no body named '" + name +
                          "'; its bodies: " + joined(names));
    }
    return id;
  }

  PositionReader position(const std::string& body_name, int axis, PositionSource source, const std::string& key) const {
    PositionReader r;
    r.source = source;
    r.axis = axis;
    r.body = body(body_name, key + ".body");
    if (source == PositionSource::kCom) {
      for (int b = 0; b < m_->nbody; ++b) {
        int a = b;
        while (a != r.body && a != 0) a = m_->body_parentid[a];
        if (a == r.body) r.subtree.push_back(b);
      }
      double mass = 0.0;
      for (int b : r.subtree) mass += m_->body_mass[b];
      if (!(mass > 0.0))
        throw TaskFileError(f_.where(key + ".body") + "body '" + body_name + "' and its subtree have no mass");
    } else if (source == PositionSource::kJoint) {
      static const char* kAxis = "xyz";
      for (int j = m_->body_jntadr[r.body]; j >= 0 && j < m_->body_jntadr[r.body] + m_->body_jntnum[r.body]; ++j) {
        if (m_->jnt_type[j] == mjJNT_FREE) {
          r.qpos_adr = m_->jnt_qposadr[j] + axis;
          break;
        }
        const mjtNum* ax = m_->jnt_axis + 3 * j;
        if (m_->jnt_type[j] == mjJNT_SLIDE && ax[axis] == 1.0 && ax[(axis + 1) % 3] == 0.0 &&
            ax[(axis + 2) % 3] == 0.0) {
          r.qpos_adr = m_->jnt_qposadr[j];
          break;
        }
      }
      if (r.qpos_adr < 0) {
        throw TaskFileError(f_.where(key + ".body") + "body '" + body_name +
                            "' has no free joint and no slide joint along " + kAxis[axis] + " (axis \"" +
                            std::string(1, kAxis[axis]) +
                            "\"), which position: joint reads; use position: frame (the body's xpos) or com");
      }
    }
    return r;
  }

  int angleJoint(const HealthyReward& h) const {
    const int b = body(h.body, "reward.healthy.body");
    if (!h.angle_joint.empty()) {
      const int j = mj_name2id(m_, mjOBJ_JOINT, h.angle_joint.c_str());
      if (j < 0)
        throw TaskFileError(f_.where("reward.healthy.angle_joint") + "the model has no joint named '" + h.angle_joint +
                            "'");
      if (m_->jnt_type[j] != mjJNT_HINGE) {
        throw TaskFileError(f_.where("reward.healthy.angle_joint") + "joint '" + h.angle_joint +
                            "' is not a hinge joint: angle_range reads a hinge's qpos (radians)");
      }
      return m_->jnt_qposadr[j];
    }
    int found = -1, count = 0;
    for (int j = m_->body_jntadr[b]; j >= 0 && j < m_->body_jntadr[b] + m_->body_jntnum[b]; ++j) {
      if (m_->jnt_type[j] == mjJNT_HINGE) found = j, ++count;
    }
    if (count != 1) {
      throw TaskFileError(f_.where("reward.healthy.angle_range") + "body '" + h.body + "' has " +
                          std::to_string(count) +
                          " hinge joints; angle_range reads the body's only hinge joint: name it with angle_joint");
    }
    return m_->jnt_qposadr[found];
  }

 private:
  const TaskFile& f_;
  const mjModel* m_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------

std::string TaskFile::where(const std::string& key) const {
  const auto it = lines.find(key);
  std::string s = "task file " + path;
  if (it != lines.end() && it->second > 0) s += ", line " + std::to_string(it->second);
  return s + ": " + key + ": ";
}

bool isTaskFilePath(const std::string& text) {
  auto ends = [&](const std::string& suffix) {
    return text.size() > suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  return ends(".yaml") || ends(".yml");
}

void TaskFile::validate() const {
  auto fail = [&](const std::string& key, const std::string& what) { throw TaskFileError(where(key) + what); };
  if (id.empty()) fail("id", "must not be empty");
  for (char c : id) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) {
      fail("id", "'" + id + "' may hold only letters, digits and ._- (it names the run's bag and groups runs)");
    }
  }
  if (model.empty()) fail("model", "is required: the MJCF file, relative to the task file");
  if (frame_skip < 1) fail("frame_skip", "is " + std::to_string(frame_skip) + " but must be >= 1");
  if (max_episode_steps < 1) fail("max_episode_steps", "is " + std::to_string(max_episode_steps) + " but must be >= 1");
  if (!(reset_noise_scale >= 0.0) || !std::isfinite(reset_noise_scale)) {
    fail("reset_noise.scale", "is " + shortNumber(reset_noise_scale) + " but must be a finite number >= 0");
  }
  if (!forward && !healthy && !ctrl_cost && !contact_cost) {
    fail("reward", "names no component: give at least one of forward, healthy, ctrl_cost, contact_cost");
  }
  auto finite = [&](const std::string& key, double v) {
    if (!std::isfinite(v)) fail(key, "is " + shortNumber(v) + " but must be a finite number");
  };
  if (forward) finite("reward.forward.weight", forward->weight);
  if (healthy) {
    finite("reward.healthy.reward", healthy->reward);
    if (healthy->state_skip < 0) fail("reward.healthy.state_skip", "must be >= 0");
    if (!healthy->angle_joint.empty() && !healthy->angle_range) {
      fail("reward.healthy.angle_joint", "is set but angle_range is not: give the range its angle must stay in");
    }
    if (lines.count("reward.healthy.state_skip") && !healthy->state_range) {
      fail("reward.healthy.state_skip", "is set but state_range is not: give the range the state must stay in");
    }
    if (lines.count("reward.healthy.z_position") && !healthy->z_range) {
      fail("reward.healthy.z_position", "is set but z_range is not: give the range the height must stay in");
    }
  }
  if (ctrl_cost) finite("reward.ctrl_cost.weight", ctrl_cost->weight);
  if (contact_cost) {
    finite("reward.contact_cost.weight", contact_cost->weight);
    if (!(contact_cost->max > 0.0)) fail("reward.contact_cost.max", "must be > 0 (.inf: no cap)");
  }
  if (observation.qpos_skip < 0) fail("observation.qpos_skip", "must be >= 0");
  if (observation.qvel_clip && !(*observation.qvel_clip > 0.0)) {
    fail("observation.qvel_clip",
         "must be > 0 (qvel is clipped into [-qvel_clip, qvel_clip]); leave it out for no clip");
  }
  if (observation.cfrc_ext_clip && !observation.cfrc_ext) {
    fail("observation.cfrc_ext_clip", "is set but cfrc_ext is false: set cfrc_ext: true or drop the clip");
  }
}

namespace {
TaskFile parseBody(const std::string& path);
}  // namespace

TaskFile parseTaskFile(const std::string& path) {
  try {
    return parseBody(path);
  } catch (const YAML::Exception& e) {
    // a YAML construct the reader does not expect (a list where a key should be, ...)
    throw TaskFileError("task file " + path + ", line " + std::to_string(e.mark.line + 1) + ": " + e.msg +
                        " (docs/task_files.md has the format)");
  }
}

namespace {
TaskFile parseBody(const std::string& path) {
  TaskFile f;
  f.path = path;
  Reader r(f);
  struct stat st;
  if (stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) {
    throw TaskFileError("task file " + path + " not found (a path relative to the current directory, or absolute)");
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::ParserException& e) {
    throw TaskFileError("task file " + path + ", line " + std::to_string(e.mark.line + 1) +
                        ": not valid YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw TaskFileError("task file " + path + ": cannot read it: " + e.what());
  }
  const Section top(r, root, "", kTopKeys);

  top.optional("id", f.id, &Reader::text);
  if (f.id.empty()) f.id = stem(path);
  const std::string model =
      top.required("model", &Reader::text, "is required: the MJCF file of the robot, relative to the task file");
  f.model = model[0] == '/' ? model : directoryOf(path) + "/" + model;
  top.optional("frame_skip", f.frame_skip, &Reader::integer);
  top.optional("max_episode_steps", f.max_episode_steps, &Reader::integer);

  top.mapping("reset_noise", kNoiseKeys, f, [](const Section& s, TaskFile& file) {
    std::string dist;  // text() refuses an empty string: empty means not given
    s.optional("distribution", dist, &Reader::text);
    if (dist == "uniform") {
      file.reset_noise = ResetNoise::kUniform;
    } else if (dist == "uniform_normal") {
      file.reset_noise = ResetNoise::kUniformNormal;
    } else if (!dist.empty()) {
      s.fail("distribution",
             "must be uniform (qpos and qvel += U(-scale, scale)) or uniform_normal "
             "(qpos += U(-scale, scale), qvel += scale * N(0, 1)); got '" +
                 dist + "'");
    }
    s.optional("scale", file.reset_noise_scale, &Reader::number);
  });

  if (!root["reward"]) r.fail("reward", "is required: a mapping of forward, healthy, ctrl_cost, contact_cost");
  const Section reward(r, root["reward"], "reward", kRewardKeys);
  reward.mapping("forward", kForwardKeys, f.forward, [](const Section& s, ForwardReward& fw) {
    fw.body = s.required("body", &Reader::text, "is required: the body whose progress is rewarded");
    s.optional("axis", fw.axis, &Reader::axis);
    s.optional("weight", fw.weight, &Reader::number);
    s.optional("position", fw.position, &Reader::position);
  });
  reward.mapping("healthy", kHealthyKeys, f.healthy, [](const Section& s, HealthyReward& h) {
    h.body = s.required("body", &Reader::text, "is required: the body whose height and angle are checked");
    s.optional("reward", h.reward, &Reader::number);
    s.optional("terminate", h.terminate, &Reader::flag);
    s.optional("z_range", h.z_range, &Reader::range);
    s.optional("z_position", h.z_position, &Reader::position);
    s.optional("angle_range", h.angle_range, &Reader::range);
    s.optional("angle_joint", h.angle_joint, &Reader::text);
    s.optional("state_range", h.state_range, &Reader::range);
    s.optional("state_skip", h.state_skip, &Reader::integer);
  });
  reward.mapping("ctrl_cost", kCtrlKeys, f.ctrl_cost, [](const Section& s, CtrlCost& c) {
    c.weight = s.required("weight", &Reader::number, "is required");
  });
  reward.mapping("contact_cost", kContactKeys, f.contact_cost, [](const Section& s, ContactCost& c) {
    c.weight = s.required("weight", &Reader::number, "is required");
    s.optional("clip", c.clip, &Reader::range);
    s.optional("max", c.max, &Reader::number);
  });

  top.mapping("observation", kObservationKeys, f.observation, [](const Section& s, ObservationLayout& o) {
    s.optional("qpos_skip", o.qpos_skip, &Reader::integer);
    s.optional("qvel_clip", o.qvel_clip, &Reader::number);
    s.optional("cfrc_ext", o.cfrc_ext, &Reader::flag);
    s.optional("cfrc_ext_clip", o.cfrc_ext_clip, &Reader::range);
  });
  f.validate();
  return f;
}
}  // namespace

LoadedTask loadTaskFile(const std::string& path) {
  const TaskFile f = parseTaskFile(path);
  LoadedTask loaded;
  try {
    loaded.model = loadModel(f.model);
  } catch (const MujocoError& e) {
    // MuJoCo's own message (with the XML line), under the key that named the file
    throw TaskFileError(f.where("model") + e.what());
  }
  const mjModel* m = loaded.model.get();
  if (m->nu <= 0)
    throw TaskFileError(f.where("model") + "the model " + f.model + " has no actuators: nothing to control");

  // resolve every name the file uses, and the kinds of joints the vocabulary reads
  Binder bind(f, m);
  std::optional<PositionReader> forward, z;
  int angle_adr = -1;
  std::vector<std::string> keys;
  if (f.forward) {
    forward = bind.position(f.forward->body, f.forward->axis, f.forward->position, "reward.forward");
    keys.push_back("reward_forward");
  }
  if (f.ctrl_cost) keys.push_back("reward_ctrl");
  if (f.contact_cost) keys.push_back("reward_contact");
  if (f.healthy) {
    const HealthyReward& h = *f.healthy;
    bind.body(h.body, "reward.healthy.body");
    if (h.z_range) z = bind.position(h.body, 2, h.z_position, "reward.healthy");
    if (h.angle_range) angle_adr = bind.angleJoint(h);
    if (h.state_range && h.state_skip > m->nq + m->nv) {
      throw TaskFileError(f.where("reward.healthy.state_skip") + "is " + std::to_string(h.state_skip) +
                          " but the state (qpos, qvel) has only " + std::to_string(m->nq + m->nv) + " entries");
    }
    keys.push_back("reward_survive");
  }
  if (f.forward) {
    keys.push_back("x_position");
    keys.push_back("x_velocity");
  }
  if (f.observation.qpos_skip > m->nq) {
    throw TaskFileError(f.where("observation.qpos_skip") + "is " + std::to_string(f.observation.qpos_skip) +
                        " but the model has only nq = " + std::to_string(m->nq) + " position coordinates");
  }

  const int observation_dim = (m->nq - f.observation.qpos_skip) + m->nv + (f.observation.cfrc_ext ? 6 * m->nbody : 0);
  const TaskSpec spec{f.id,           f.model, f.frame_skip, f.max_episode_steps, f.reset_noise, f.reset_noise_scale,
                      observation_dim};
  if (spec.observation_dim < 1) {
    throw TaskFileError(f.where("observation.qpos_skip") + "leaves an empty observation");
  }
  loaded.task = std::make_shared<FileTask>(spec, keys, f, forward, z, angle_adr);
  return loaded;
}

}  // namespace cemsac::env
