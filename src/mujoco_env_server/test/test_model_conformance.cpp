// Conformance of the project's MJCF models (models/*.xml) with the Gym v3/v2 benchmark models.
//
// The benchmark tasks are defined by OpenAI's model files (gym/envs/mujoco/assets, MIT). The
// project ships its own files, written here, and this test proves that each one compiles
// (mj_loadXML, MuJoCo 2.2.2) to the same physical model as its reference:
//
//   - every compiled mjModel size, option, statistic and array that physics reads is equal,
//     exactly (doubles with ==), and bodies, joints, geoms, sites, actuators and tendons carry the
//     same names in the same order (the order defines the qpos/qvel/obs/action layouts);
//   - from the same random start, under the same random controls (20% past the ctrlrange so that
//     clamping is exercised), 300 mj_step calls give bit-identical states, kinematics, com-based
//     quantities, forces and contacts at every step, with contact forces both as mj_step leaves
//     them (parity mode: zeros) and after mj_rnePostConstraint (contact_forces mode);
//   - a negative control: one of our models with one body mass off in the 7th significant digit
//     fails both checks, so the checks can fail.
//
// Only visual fields may differ (textures, materials, lights, cameras, colours: see
// isExempt()), and the <custom> numerics that gym ignores.
//
// The reference files are reference data for this test only. They are read from
// $CEMSAC_SHARED_DIR/reference/gym_mujoco_assets (environment variable, else the compile-time
// CEMSAC_SHARED_DIR); without them every test skips. Links libmujoco and gtest only: no ROS, no
// project code.

#include <gtest/gtest.h>
#include <mujoco/mjxmacro.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <unordered_set>
#include <vector>

// CMake defines both as absolute paths; these fallbacks serve a plain g++ build run from test/
#ifndef MUJOCO_ENV_MODEL_DIR
#define MUJOCO_ENV_MODEL_DIR "../models"
#endif
#ifndef CEMSAC_SHARED_DIR
#define CEMSAC_SHARED_DIR "../../../../shared"
#endif

namespace {

namespace fs = std::filesystem;

// the eight model files, one per task (same name in models/ and in the reference directory)
const char* const kModelFiles[] = {
    "hopper.xml",   "walker2d.xml",        "half_cheetah.xml",      "ant.xml",
    "humanoid.xml", "humanoidstandup.xml", "inverted_pendulum.xml", "inverted_double_pendulum.xml",
};

constexpr int kTrajectorySteps = 300;   // mj_step calls per trajectory
constexpr double kStartNoise = 0.05;    // qpos, qvel += U(-kStartNoise, kStartNoise)
constexpr double kCtrlOvershoot = 1.2;  // controls drawn from the ctrlrange widened by this
constexpr uint64_t kTrajectorySeed = 20220912;
constexpr int kMaxReportedPerField = 4;  // mismatching indices printed per field

//---------------------------------- paths ---------------------------------------------------------

// the shared directory: $CEMSAC_SHARED_DIR if set, else the compile-time default
std::string sharedDir() {
  const char* env = std::getenv("CEMSAC_SHARED_DIR");
  return (env && *env) ? std::string(env) : std::string(CEMSAC_SHARED_DIR);
}

std::string referenceDir() { return sharedDir() + "/reference/gym_mujoco_assets"; }
std::string referencePath(const std::string& file) { return referenceDir() + "/" + file; }
std::string ourPath(const std::string& file) { return std::string(MUJOCO_ENV_MODEL_DIR) + "/" + file; }

//---------------------------------- mujoco boundary -----------------------------------------------

struct MujocoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// warnings raised through mju_user_warning since the current test began
std::vector<std::string>& warningLog() {
  static std::vector<std::string> log;
  return log;
}

// mju_error must not return (MuJoCo's default handler waits for Enter, then exits)
void throwOnError(const char* msg) { throw MujocoError(std::string("MuJoCo error: ") + msg); }
void logWarning(const char* msg) { warningLog().emplace_back(msg); }

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// compile an MJCF file; throws with the compiler's message on failure
ModelPtr loadModel(const std::string& path) {
  char error[1024] = "";
  ModelPtr m(mj_loadXML(path.c_str(), nullptr, error, sizeof(error)));
  if (!m) {
    throw std::runtime_error("mj_loadXML(" + path + ") failed: " + error);
  }
  if (error[0]) {
    warningLog().push_back("mj_loadXML(" + path + "): " + error);
  }
  return m;
}

DataPtr makeData(const mjModel* m) {
  DataPtr d(mj_makeData(m));
  if (!d) throw std::runtime_error("mj_makeData failed");
  return d;
}

//---------------------------------- model comparison ----------------------------------------------

// printable value of one array element (doubles with 17 significant digits)
template <class T>
std::string show(T v) {
  std::ostringstream s;
  if constexpr (std::is_floating_point_v<T>) {
    s.precision(17);
    s << v;
  } else {
    s << static_cast<long long>(v);
  }
  return s.str();
}

// every difference found between our model and the reference, by field
struct ModelDiff {
  std::vector<std::string> lines;  // human-readable, one per reported mismatch
  std::set<std::string> fields;    // names of the fields that differ
  std::set<std::string> compared;  // names of the fields that were compared

  void add(const std::string& field, const std::string& what) {
    fields.insert(field);
    lines.push_back(field + what);
  }
  bool empty() const { return fields.empty(); }
  std::string text() const {
    std::string s;
    for (const auto& l : lines) s += "  " + l + "\n";
    return s;
  }
};

// compare two arrays of rows x cols elements exactly; report field[index] (row, col) and values
template <class T>
void compareArray(ModelDiff& diff, const std::string& field, const T* ours, int our_rows, const T* ref, int ref_rows,
                  int cols) {
  diff.compared.insert(field);
  if (our_rows != ref_rows) {
    diff.add(field, ": " + std::to_string(our_rows) + " rows here, " + std::to_string(ref_rows) + " in the reference");
    return;
  }
  int reported = 0, differing = 0;
  for (int i = 0; i < our_rows * cols; ++i) {
    if (ours[i] == ref[i]) continue;
    ++differing;
    if (reported++ < kMaxReportedPerField) {
      diff.add(field, "[" + std::to_string(i) + "] (row " + std::to_string(i / cols) + ", col " +
                          std::to_string(i % cols) + "): ours=" + show(ours[i]) + " reference=" + show(ref[i]));
    }
  }
  if (differing > reported) {
    diff.add(field, ": " + std::to_string(differing - reported) + " more elements differ");
  }
}

template <class T>
void compareScalar(ModelDiff& diff, const std::string& field, T ours, T ref) {
  compareArray(diff, field, &ours, 1, &ref, 1, 1);
}

// fields exempt from the comparison: those that only rendering reads (textures, materials,
// lights, cameras, skins, colours), which our files may write differently, and the following.
// numeric_*: the <custom><numeric> entries (ant's init_qpos, the double pendulum's frame_skip)
// that gym ignores (init_qpos is qpos0, frame_skip is fixed in the env). nbuffer follows from all
// the rest, textures included. names are compared per object, by mj_id2name, below.
bool isExempt(const std::string& f) {
  static const char* const kPrefixes[] = {"cam_", "light_", "tex_", "mat_", "skin_", "name_", "numeric_"};
  static const std::unordered_set<std::string> kFields = {
      "ncam",         "nlight", "ntex",       "ntexdata",  "nmat",       "nnames",    "nbuffer",      "nnumeric",
      "nnumericdata", "names",  "geom_matid", "geom_rgba", "site_matid", "site_rgba", "tendon_matid", "tendon_rgba",
  };
  for (const char* p : kPrefixes) {
    if (f.rfind(p, 0) == 0) return true;
  }
  return kFields.count(f) > 0;
}

// the fields the task contract names explicitly; the comparison must visit every one of them
// clang-format off
const char* const kContractFields[] = {
    "nq", "nv", "nu", "na", "nbody", "njnt", "ngeom", "nsite", "nmocap", "neq", "ntendon",
    "nsensor", "opt.timestep", "opt.integrator", "opt.solver", "opt.iterations",
    "opt.tolerance", "opt.noslip_iterations", "opt.gravity", "opt.wind", "opt.density",
    "opt.viscosity", "opt.cone", "opt.jacobian", "opt.impratio", "opt.o_margin", "opt.o_solref",
    "opt.o_solimp", "opt.disableflags", "opt.enableflags", "opt.collision", "body_parentid",
    "body_pos", "body_quat", "body_ipos", "body_iquat", "body_mass", "body_inertia",
    "body names", "jnt_type", "jnt_bodyid", "jnt_qposadr", "jnt_dofadr", "jnt_axis", "jnt_pos",
    "jnt_limited", "jnt_range", "jnt_stiffness", "jnt_margin", "jnt_solref", "jnt_solimp",
    "joint names", "qpos0", "qpos_spring", "dof_armature", "dof_damping", "dof_frictionloss",
    "dof_bodyid", "geom_type", "geom_size", "geom_pos", "geom_quat", "geom_bodyid",
    "geom_contype", "geom_conaffinity", "geom_condim", "geom_friction", "geom_solref",
    "geom_solimp", "geom_solmix", "geom_margin", "geom_gap", "geom_priority", "geom names",
    "site_pos", "site_quat", "site_size", "site_bodyid", "site names", "actuator_trntype",
    "actuator_trnid", "actuator_gear", "actuator_ctrllimited", "actuator_ctrlrange",
    "actuator_forcelimited", "actuator_forcerange", "actuator_gaintype", "actuator_gainprm",
    "actuator_biastype", "actuator_biasprm", "actuator_dyntype", "actuator names",
    "tendon names", "eq_type", "tendon_adr", "stat.meaninertia",
};
// clang-format on

// one array of mjModel, as listed by MJMODEL_POINTERS
struct ArrayView {
  std::string name;
  char kind;  // 'd' mjtNum, 'i' int, 'b' mjtByte, 'f' float, 'c' char
  const void* data;
  int rows, cols;
};

std::vector<ArrayView> modelArrays(const mjModel* m) {
  std::vector<ArrayView> arrays;
  MJMODEL_POINTERS_PREAMBLE(m)
  auto kindOf = [](const auto* p) -> char {
    using T = std::remove_cv_t<std::remove_pointer_t<decltype(p)>>;
    if constexpr (std::is_same_v<T, mjtNum>) return 'd';
    if constexpr (std::is_same_v<T, int>) return 'i';
    if constexpr (std::is_same_v<T, mjtByte>) return 'b';
    if constexpr (std::is_same_v<T, float>) return 'f';
    return 'c';
  };
#define X(type, name, nr, nc) arrays.push_back({#name, kindOf(m->name), m->name, m->nr, static_cast<int>(nc)});
  MJMODEL_POINTERS
#undef X
  return arrays;
}

// names of the objects of one type, in id order ("" for an unnamed object)
void compareNames(ModelDiff& diff, const std::string& field, const mjModel* ours, const mjModel* ref, mjtObj type,
                  int our_n, int ref_n) {
  diff.compared.insert(field);
  if (our_n != ref_n) {
    diff.add(field, ": " + std::to_string(our_n) + " here, " + std::to_string(ref_n) + " in the reference");
    return;
  }
  for (int i = 0; i < our_n; ++i) {
    const char* a = mj_id2name(ours, type, i);
    const char* b = mj_id2name(ref, type, i);
    std::string sa = a ? a : "", sb = b ? b : "";
    if (sa != sb) {
      diff.add(field, "[" + std::to_string(i) + "]: ours=\"" + sa + "\" reference=\"" + sb + "\"");
    }
  }
}

// the full comparison: sizes, options, statistics, every physics array, object names
ModelDiff compareModels(const mjModel* ours, const mjModel* ref) {
  ModelDiff diff;

  // sizes
#define X(name) \
  if (!isExempt(#name)) compareScalar(diff, #name, ours->name, ref->name);
  MJMODEL_INTS
#undef X

  // physics options
#define X(type, name) compareScalar(diff, "opt." #name, ours->opt.name, ref->opt.name);
  MJOPTION_SCALARS
#undef X
#define X(name, size) compareArray(diff, "opt." #name, ours->opt.name, 1, ref->opt.name, 1, size);
  MJOPTION_VECTORS
#undef X

  // statistics (the solver scales its tolerance by meaninertia)
  compareScalar(diff, "stat.meaninertia", ours->stat.meaninertia, ref->stat.meaninertia);
  compareScalar(diff, "stat.meanmass", ours->stat.meanmass, ref->stat.meanmass);
  compareScalar(diff, "stat.meansize", ours->stat.meansize, ref->stat.meansize);
  compareScalar(diff, "stat.extent", ours->stat.extent, ref->stat.extent);
  compareArray(diff, "stat.center", ours->stat.center, 1, ref->stat.center, 1, 3);

  // every array that is not exempt
  const std::vector<ArrayView> a = modelArrays(ours), b = modelArrays(ref);
  for (size_t k = 0; k < a.size(); ++k) {
    const ArrayView& x = a[k];
    const ArrayView& y = b[k];
    if (isExempt(x.name)) continue;
    if (x.cols != y.cols) {
      diff.add(x.name,
               ": " + std::to_string(x.cols) + " columns here, " + std::to_string(y.cols) + " in the reference");
      continue;
    }
    switch (x.kind) {
      case 'd':
        compareArray(diff, x.name, static_cast<const mjtNum*>(x.data), x.rows, static_cast<const mjtNum*>(y.data),
                     y.rows, x.cols);
        break;
      case 'i':
        compareArray(diff, x.name, static_cast<const int*>(x.data), x.rows, static_cast<const int*>(y.data), y.rows,
                     x.cols);
        break;
      case 'b':
        compareArray(diff, x.name, static_cast<const mjtByte*>(x.data), x.rows, static_cast<const mjtByte*>(y.data),
                     y.rows, x.cols);
        break;
      case 'f':
        compareArray(diff, x.name, static_cast<const float*>(x.data), x.rows, static_cast<const float*>(y.data), y.rows,
                     x.cols);
        break;
      default:
        compareArray(diff, x.name, static_cast<const char*>(x.data), x.rows, static_cast<const char*>(y.data), y.rows,
                     x.cols);
        break;
    }
  }

  // names, per object type
  compareNames(diff, "body names", ours, ref, mjOBJ_BODY, ours->nbody, ref->nbody);
  compareNames(diff, "joint names", ours, ref, mjOBJ_JOINT, ours->njnt, ref->njnt);
  compareNames(diff, "geom names", ours, ref, mjOBJ_GEOM, ours->ngeom, ref->ngeom);
  compareNames(diff, "site names", ours, ref, mjOBJ_SITE, ours->nsite, ref->nsite);
  compareNames(diff, "actuator names", ours, ref, mjOBJ_ACTUATOR, ours->nu, ref->nu);
  compareNames(diff, "tendon names", ours, ref, mjOBJ_TENDON, ours->ntendon, ref->ntendon);
  compareNames(diff, "sensor names", ours, ref, mjOBJ_SENSOR, ours->nsensor, ref->nsensor);
  compareNames(diff, "equality names", ours, ref, mjOBJ_EQUALITY, ours->neq, ref->neq);
  compareNames(diff, "key names", ours, ref, mjOBJ_KEY, ours->nkey, ref->nkey);
  return diff;
}

//---------------------------------- trajectory comparison -----------------------------------------

// splitmix64: a fixed, library-independent stream of uniform numbers in [0, 1)
struct Uniform {
  uint64_t state;
  double operator()() {
    uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }
  double in(double lo, double hi) { return lo + (hi - lo) * (*this)(); }
};

// the first difference seen between two simulations, if any
struct TrajectoryDiff {
  int step = -1;         // -1: none; 0: after the initial mj_forward; k: after step k
  std::string what;      // "field[index]: ours=... reference=..."
  int max_contacts = 0;  // most contacts seen at once (shows the contact path ran)
  int clamped = 0;       // controls drawn outside the ctrlrange (MuJoCo clamps them)
  bool diverged() const { return step >= 0; }
};

// bitwise comparison of two mjtNum arrays (so that -0 and +0, or two NaNs, are told apart too)
bool sameBits(const char* field, const mjtNum* a, const mjtNum* b, int n, std::string& what) {
  for (int i = 0; i < n; ++i) {
    if (std::memcmp(&a[i], &b[i], sizeof(mjtNum)) != 0) {
      what = std::string(field) + "[" + std::to_string(i) + "]: ours=" + show(a[i]) + " reference=" + show(b[i]);
      return false;
    }
  }
  return true;
}

bool sameInt(const char* field, int a, int b, std::string& what) {
  if (a == b) return true;
  what = std::string(field) + ": ours=" + std::to_string(a) + " reference=" + std::to_string(b);
  return false;
}

// compare everything an env step or an observation can read; both models have equal sizes
bool sameState(const mjModel* m, const mjData* a, const mjData* b, std::string& what) {
  if (!sameInt("ncon", a->ncon, b->ncon, what) || !sameInt("nefc", a->nefc, b->nefc, what)) {
    return false;
  }
  const int nb = m->nbody, nv = m->nv;
  // state, then derived quantities in pipeline order
  bool same = sameBits("time", &a->time, &b->time, 1, what) && sameBits("qpos", a->qpos, b->qpos, m->nq, what) &&
              sameBits("qvel", a->qvel, b->qvel, nv, what) && sameBits("act", a->act, b->act, m->na, what) &&
              sameBits("qacc", a->qacc, b->qacc, nv, what) &&
              sameBits("qacc_warmstart", a->qacc_warmstart, b->qacc_warmstart, nv, what) &&
              sameBits("xpos", a->xpos, b->xpos, 3 * nb, what) && sameBits("xquat", a->xquat, b->xquat, 4 * nb, what) &&
              sameBits("xipos", a->xipos, b->xipos, 3 * nb, what) &&
              sameBits("xanchor", a->xanchor, b->xanchor, 3 * m->njnt, what) &&
              sameBits("geom_xpos", a->geom_xpos, b->geom_xpos, 3 * m->ngeom, what) &&
              sameBits("geom_xmat", a->geom_xmat, b->geom_xmat, 9 * m->ngeom, what) &&
              sameBits("site_xpos", a->site_xpos, b->site_xpos, 3 * m->nsite, what) &&
              sameBits("subtree_com", a->subtree_com, b->subtree_com, 3 * nb, what) &&
              sameBits("cinert", a->cinert, b->cinert, 10 * nb, what) &&
              sameBits("cvel", a->cvel, b->cvel, 6 * nb, what) &&
              sameBits("ten_length", a->ten_length, b->ten_length, m->ntendon, what) &&
              sameBits("actuator_length", a->actuator_length, b->actuator_length, m->nu, what) &&
              sameBits("actuator_force", a->actuator_force, b->actuator_force, m->nu, what) &&
              sameBits("qfrc_actuator", a->qfrc_actuator, b->qfrc_actuator, nv, what) &&
              sameBits("qfrc_passive", a->qfrc_passive, b->qfrc_passive, nv, what) &&
              sameBits("qfrc_bias", a->qfrc_bias, b->qfrc_bias, nv, what) &&
              sameBits("qfrc_constraint", a->qfrc_constraint, b->qfrc_constraint, nv, what) &&
              sameBits("efc_force", a->efc_force, b->efc_force, a->nefc, what) &&
              sameBits("cfrc_ext", a->cfrc_ext, b->cfrc_ext, 6 * nb, what);
  if (!same) return false;
  // contacts: which geoms, where, how deep
  for (int i = 0; i < a->ncon; ++i) {
    const mjContact& ca = a->contact[i];
    const mjContact& cb = b->contact[i];
    const std::string c = "contact[" + std::to_string(i) + "].";
    if (!sameInt((c + "geom1").c_str(), ca.geom1, cb.geom1, what) ||
        !sameInt((c + "geom2").c_str(), ca.geom2, cb.geom2, what) ||
        !sameBits((c + "dist").c_str(), &ca.dist, &cb.dist, 1, what) ||
        !sameBits((c + "pos").c_str(), ca.pos, cb.pos, 3, what) ||
        !sameBits((c + "frame").c_str(), ca.frame, cb.frame, 9, what)) {
      return false;
    }
  }
  return true;
}

// mjData's warning counters, as a message ("" when none was raised)
std::string raisedWarnings(const mjData* d) {
  std::string s;
  for (int i = 0; i < mjNWARNING; ++i) {
    if (d->warning[i].number) {
      s += "warning " + std::to_string(i) + " raised " + std::to_string(d->warning[i].number) + " times (last info " +
           std::to_string(d->warning[i].lastinfo) + "); ";
    }
  }
  return s;
}

// the twin simulation: same perturbed start and same control sequence for both models, compared
// after mj_forward and after every mj_step; stops at the first difference
TrajectoryDiff runTwin(const mjModel* ours, const mjModel* ref, int steps, double* final_qpos_gap = nullptr) {
  DataPtr da = makeData(ours), db = makeData(ref);
  Uniform rng{kTrajectorySeed};
  TrajectoryDiff result;
  auto fail = [&](int step, const std::string& what) {
    result.step = step;
    result.what = what;
  };

  // start: qpos0 and zero velocity, perturbed
  std::vector<mjtNum> dq(ours->nq), dv(ours->nv), ctrl(ours->nu);
  for (auto& x : dq) x = rng.in(-kStartNoise, kStartNoise);
  for (auto& x : dv) x = rng.in(-kStartNoise, kStartNoise);
  for (mjData* d : {da.get(), db.get()}) {
    const mjModel* m = d == da.get() ? ours : ref;
    mj_resetData(m, d);
    for (int i = 0; i < m->nq; ++i) d->qpos[i] = m->qpos0[i] + dq[i];
    for (int i = 0; i < m->nv; ++i) d->qvel[i] = dv[i];
    mj_forward(m, d);
  }
  std::string what;
  if (!sameState(ours, da.get(), db.get(), what)) fail(0, what);

  int done = 0;  // mj_step calls so far
  for (int step = 1; step <= steps && !result.diverged(); ++step) {
    // controls uniform in the ctrlrange widened by kCtrlOvershoot (MuJoCo clamps the excess)
    for (int i = 0; i < ours->nu; ++i) {
      const mjtNum lo = ours->actuator_ctrlrange[2 * i], hi = ours->actuator_ctrlrange[2 * i + 1];
      const mjtNum mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo) * kCtrlOvershoot;
      ctrl[i] = ours->actuator_ctrllimited[i] ? rng.in(mid - half, mid + half) : rng.in(-1, 1);
      result.clamped += ctrl[i] < lo || ctrl[i] > hi;
    }
    mju_copy(da->ctrl, ctrl.data(), ours->nu);
    mju_copy(db->ctrl, ctrl.data(), ref->nu);
    mj_step(ours, da.get());
    mj_step(ref, db.get());
    done = step;
    result.max_contacts = std::max(result.max_contacts, da->ncon);

    // parity mode: the state and cfrc_ext as mj_step leaves them
    if (!sameState(ours, da.get(), db.get(), what)) {
      fail(step, what);
      break;
    }
    // contact_forces mode: real contact forces from mj_rnePostConstraint (outputs only, so the
    // next step is unaffected)
    mj_rnePostConstraint(ours, da.get());
    mj_rnePostConstraint(ref, db.get());
    if (!sameBits("cfrc_ext (after mj_rnePostConstraint)", da->cfrc_ext, db->cfrc_ext, 6 * ours->nbody, what) ||
        !sameBits("cacc", da->cacc, db->cacc, 6 * ours->nbody, what) ||
        !sameBits("cfrc_int", da->cfrc_int, db->cfrc_int, 6 * ours->nbody, what)) {
      fail(step, what);
      break;
    }
  }

  // carry on to the end when asked how far apart the two end up
  if (final_qpos_gap) {
    for (; done < steps; ++done) {
      mj_step(ours, da.get());
      mj_step(ref, db.get());
    }
    double gap = 0;
    for (int i = 0; i < ours->nq; ++i) gap = std::max(gap, std::fabs(da->qpos[i] - db->qpos[i]));
    *final_qpos_gap = gap;
  }

  const std::string warned = raisedWarnings(da.get()) + raisedWarnings(db.get());
  if (!warned.empty()) warningLog().push_back(warned);
  return result;
}

//---------------------------------- fixtures ------------------------------------------------------

// installs the error and warning handlers, skips without the reference models, and fails any test
// during which MuJoCo raised a warning
class MujocoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(mj_version(), mjVERSION_HEADER) << "libmujoco and its headers differ in version";
    mju_user_error = throwOnError;
    mju_user_warning = logWarning;
    warningLog().clear();
    if (!fs::is_directory(referenceDir())) {
      GTEST_SKIP() << "reference models not found at " << referenceDir()
                   << ": the conformance test needs ../shared beside the workspace (CI has it)";
    }
  }
  void TearDown() override {
    for (const auto& w : warningLog()) ADD_FAILURE() << "MuJoCo warning: " << w;
    mju_user_error = nullptr;
    mju_user_warning = nullptr;
  }
};

class ModelConformance : public MujocoTest, public ::testing::WithParamInterface<const char*> {};

//---------------------------------- tests ---------------------------------------------------------

// every compiled field that physics reads is equal, and every contract field was compared
TEST_P(ModelConformance, CompiledFieldsAreIdentical) {
  const std::string file = GetParam();
  ASSERT_NE(fs::canonical(ourPath(file)), fs::canonical(referencePath(file)))
      << "the test would compare a file with itself";
  ModelPtr ours = loadModel(ourPath(file));
  ModelPtr ref = loadModel(referencePath(file));

  const ModelDiff diff = compareModels(ours.get(), ref.get());
  EXPECT_TRUE(diff.empty()) << file << " differs from the reference in " << diff.fields.size() << " fields:\n"
                            << diff.text();
  for (const char* f : kContractFields) {
    EXPECT_TRUE(diff.compared.count(f)) << "field " << f << " was never compared";
  }
}

// the same start and controls give bit-identical simulations for kTrajectorySteps steps
TEST_P(ModelConformance, TrajectoryIsBitIdentical) {
  const std::string file = GetParam();
  ModelPtr ours = loadModel(ourPath(file));
  ModelPtr ref = loadModel(referencePath(file));
  ASSERT_TRUE(ours->nq == ref->nq && ours->nv == ref->nv && ours->nu == ref->nu && ours->nbody == ref->nbody &&
              ours->nsite == ref->nsite && ours->ngeom == ref->ngeom && ours->njnt == ref->njnt &&
              ours->ntendon == ref->ntendon && ours->na == ref->na)
      << "sizes differ; see CompiledFieldsAreIdentical";

  const TrajectoryDiff t = runTwin(ours.get(), ref.get(), kTrajectorySteps);
  EXPECT_FALSE(t.diverged()) << file << ": first difference after step " << t.step << " of " << kTrajectorySteps << ": "
                             << t.what;
  EXPECT_GT(t.clamped, 0) << "no control was drawn outside the ctrlrange";
  std::printf("[          ] %s: %d steps bit-identical, up to %d contacts, %d controls clamped\n", file.c_str(),
              kTrajectorySteps, t.max_contacts, t.clamped);
}

// our file is written in the project, not copied: fewer than half of its attribute-bearing lines
// (those with an '='), whitespace-trimmed, occur in the reference file
TEST_P(ModelConformance, IsWrittenInTheProject) {
  const std::string file = GetParam();
  auto attributeLines = [](const std::string& path) {
    std::ifstream in(path);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) {
      const auto first = line.find_first_not_of(" \t\r");
      if (first == std::string::npos) continue;
      line = line.substr(first, line.find_last_not_of(" \t\r") - first + 1);
      if (line.find('=') != std::string::npos) lines.push_back(line);
    }
    return lines;
  };
  const std::vector<std::string> ours = attributeLines(ourPath(file));
  const std::vector<std::string> ref = attributeLines(referencePath(file));
  const std::set<std::string> ref_set(ref.begin(), ref.end());
  ASSERT_FALSE(ours.empty()) << "cannot read " << ourPath(file);
  int shared = 0;
  for (const auto& l : ours) shared += ref_set.count(l) ? 1 : 0;
  EXPECT_LT(2 * shared, static_cast<int>(ours.size()))
      << file << ": " << shared << " of " << ours.size() << " attribute lines are identical to lines of the reference";
}

INSTANTIATE_TEST_SUITE_P(GymTasks, ModelConformance, ::testing::ValuesIn(kModelFiles),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           std::string name = info.param;
                           name = name.substr(0, name.find('.'));
                           return name;
                         });

// negative control: one of our models with one body mass changed in the 7th significant digit
// (the foot's density 1000 -> 1000.001) must fail both checks against the reference
class NegativeControl : public MujocoTest {};

// the fixture's handlers: mju_error throws instead of exiting, mju_warning is recorded
TEST_F(NegativeControl, MujocoErrorsThrowAndWarningsAreRecorded) {
  EXPECT_THROW(mju_error("probe"), MujocoError);
  mju_warning("probe");
  ASSERT_EQ(warningLog().size(), 1u);
  EXPECT_EQ(warningLog().front(), "probe");
  warningLog().clear();  // expected here; any other warning fails the test in TearDown
}

TEST_F(NegativeControl, MassOffInSeventhDigitIsCaught) {
  const std::string file = "hopper.xml";
  const std::string foot = "name=\"foot_geom\"";

  // our file, with a density attribute added to the foot geom
  std::ifstream in(ourPath(file));
  ASSERT_TRUE(in) << "cannot read " << ourPath(file);
  std::stringstream buf;
  buf << in.rdbuf();
  std::string xml = buf.str();
  const size_t at = xml.find(foot);
  ASSERT_NE(at, std::string::npos) << file << " has no " << foot;
  xml.insert(at + foot.size(), " density=\"1000.001\"");

  // mj_loadXMLString does not exist in MuJoCo 2.2: go through a temporary file
  const fs::path tmp = fs::temp_directory_path() / ("cemsac_conformance_" + std::to_string(::getpid()) + "_" + file);
  {
    std::ofstream out(tmp);
    out << xml;
    ASSERT_TRUE(out.good()) << "cannot write " << tmp;
  }
  ModelPtr changed;
  try {
    changed = loadModel(tmp.string());
  } catch (...) {
    fs::remove(tmp);
    throw;
  }
  fs::remove(tmp);
  ModelPtr ref = loadModel(referencePath(file));

  // the field comparison names the foot's mass
  const int foot_body = mj_name2id(ref.get(), mjOBJ_BODY, "foot");
  ASSERT_GE(foot_body, 0);
  const double relative = changed->body_mass[foot_body] / ref->body_mass[foot_body] - 1;
  EXPECT_NEAR(relative, 1e-6, 1e-9) << "the edit should change the mass in the 7th digit";
  const ModelDiff diff = compareModels(changed.get(), ref.get());
  EXPECT_TRUE(diff.fields.count("body_mass")) << "body_mass not reported; report was:\n" << diff.text();
  EXPECT_TRUE(diff.fields.count("body_inertia")) << diff.text();

  // the trajectories part, and stay apart to the end
  double gap = 0;
  const TrajectoryDiff t = runTwin(changed.get(), ref.get(), kTrajectorySteps, &gap);
  EXPECT_TRUE(t.diverged()) << "a mass off by 1e-6 went unnoticed for " << kTrajectorySteps << " steps";
  EXPECT_GT(gap, 0.0) << "the trajectories parted, then met again";
  std::string fields, mass_line;
  for (const auto& f : diff.fields) fields += (fields.empty() ? "" : ", ") + f;
  for (const auto& l : diff.lines) {
    if (mass_line.empty() && l.rfind("body_mass", 0) == 0) mass_line = l;
  }
  std::printf(
      "[          ] negative control: fields differ: %s; %s; trajectories part after "
      "step %d (%s); max |qpos gap| after %d steps: %.3g\n",
      fields.c_str(), mass_line.c_str(), t.step, t.what.c_str(), kTrajectorySteps, gap);
}

}  // namespace
