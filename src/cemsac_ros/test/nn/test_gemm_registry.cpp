// The GEMM backend registry is open: a backend that exists only in this test (plain Eigen
// products, a few dozen lines) is one GemmBackendRecord and one registerGemmBackend() call. From
// then on it is a valid `gemm_backend:` of a run (validated, recorded, read back from a
// checkpoint's entries), a SAC agent's networks compute on it within float rounding of OpenBLAS,
// and a trainer trains on it. docs/extending.md, "A GEMM backend", walks through it.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <cemsac_common/rng.hpp>

#include <Eigen/Core>

#include "cemsac/algo/trainer.hpp"
#include "cemsac/env/fake_env.hpp"
#include "cemsac/nn/gemm/backend.hpp"
#include "cemsac/nn/mlp.hpp"
#include "cemsac/rl/sac.hpp"
#include "random_batch.hpp"

namespace cemsac::nn {
namespace {

// row-major matrices over the workspace's buffers (rows are samples, W is out x in)
using Mat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
Eigen::Map<Mat> mat(float* p, int r, int c) { return Eigen::Map<Mat>(p, r, c); }
Eigen::Map<const Mat> mat(const float* p, int r, int c) { return Eigen::Map<const Mat>(p, r, c); }

// every kernel call, so that a test can tell the backend's products ran (not OpenBLAS's)
std::atomic<int64_t> g_calls{0};

// One workspace's kernels: each product of a layer as an Eigen expression on the row-major
// buffers, for any row range whose input is contiguous (the handle is the row count).
class EigenKernels : public MlpKernels {
 public:
  explicit EigenKernels(const MlpShape& shape) : shape_(shape) {}

  int entry(int r0, int r1, int ldx) const override { return ldx == shape_.sizes[0] ? r1 - r0 : -1; }

  void forwardLayer(int e, int l, const float* x, const float* w, const float* b, float* y, const uint16_t*) override {
    ++g_calls;
    const int in = shape_.sizes[l], out = shape_.sizes[l + 1];
    auto Y = mat(y, e, out);
    Y.noalias() = mat(x, e, in) * mat(w, out, in).transpose();
    Y.rowwise() += Eigen::Map<const Eigen::RowVectorXf>(b, out);
    if (l + 2 == static_cast<int>(shape_.sizes.size())) return;  // the output layer is linear
    switch (static_cast<Activation>(shape_.activation)) {
      case Activation::kRelu:
        Y = Y.cwiseMax(0.0f);
        break;
      case Activation::kTanh:
        Y = Y.array().tanh().matrix();
        break;
      case Activation::kLeakyRelu:
        Y = Y.unaryExpr([](float z) { return z > 0 ? z : static_cast<float>(kLeakyReluSlope) * z; });
        break;
    }
  }

  void backwardLayer(int e, int l, const float* delta, const float* x, const float* w, float* gw,
                     float* next) override {
    ++g_calls;
    const int in = shape_.sizes[l], out = shape_.sizes[l + 1];
    if (gw) mat(gw, out, in).noalias() = mat(delta, e, out).transpose() * mat(x, e, in);
    if (next) mat(next, e, in).noalias() = mat(delta, e, out) * mat(w, out, in);
  }

  void backwardInputColumns(int e, const float* delta, const float* x, const float* w, float* gw, float* dxc) override {
    ++g_calls;
    const int in = shape_.sizes[0], out = shape_.sizes[1];
    if (gw) mat(gw, out, in).noalias() = mat(delta, e, out).transpose() * mat(x, e, in);
    mat(dxc, e, shape_.dx_count).noalias() =
        mat(delta, e, out) * mat(w, out, in).middleCols(shape_.dx_first, shape_.dx_count);
  }

  std::unique_ptr<MlpKernels> clone() const override { return std::make_unique<EigenKernels>(shape_); }
  bool bf16() const override { return false; }
  std::string describe() const override { return "test_eigen (Eigen products, fp32)"; }

 private:
  MlpShape shape_;
};

// The backend's record: fp32 only, always available, no check beyond OpenBLAS's.
GemmBackendRecord eigenBackend() {
  GemmBackendRecord b;
  b.name = "test_eigen";
  b.make = [](const MlpShape& shape, int, const GemmConfig&) { return std::make_unique<EigenKernels>(shape); };
  return b;
}

// Registers it once per process (gtest may repeat the tests).
void registerEigenBackend() {
  static const bool done = [] {
    registerGemmBackend(eigenBackend());
    return true;
  }();
  (void)done;
}

std::string thrown(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(GemmRegistry, ATestBackendIsOneRecordAndOneRegistration) {
  const auto& names = gemmBackendNames();
  const bool registered_before = std::find(names.begin(), names.end(), "test_eigen") != names.end();
  GemmConfig c;
  c.backend = "test_eigen";
  if (!registered_before) {  // unknown until registered, and the error lists what is there
    EXPECT_NE(thrown([&] { resolve(c); }).find("openblas, onednn"), std::string::npos);
  }
  registerEigenBackend();
  EXPECT_NE(std::find(names.begin(), names.end(), "test_eigen"), names.end());
  EXPECT_EQ(resolve(c).backend, "test_eigen");
  EXPECT_EQ(gemmSelfCheck(c), "");
  // a backend without bf16 refuses it, naming itself
  c.precision = Precision::kBf16;
  EXPECT_NE(thrown([&] { resolve(c); }).find("test_eigen has no bf16 GEMM"), std::string::npos);
  // malformed and taken names are refused
  EXPECT_NE(thrown([] { registerGemmBackend(eigenBackend()); }).find("already registered"), std::string::npos);
  GemmBackendRecord bad;
  bad.name = "auto";
  EXPECT_NE(thrown([&] { registerGemmBackend(bad); }).find("invalid"), std::string::npos);
  bad.name = "Eigen Backend";
  EXPECT_NE(thrown([&] { registerGemmBackend(bad); }).find("invalid"), std::string::npos);
}

using test::randomBatch;

// SAC's actor, critics and alpha after `updates` updates on one batch, on backend g.
std::vector<float> trainedSac(const GemmConfig& g, int updates) {
  rl::SacConfig c;
  c.gemm = g;
  c.hidden = {32, 32};
  c.batch_size = 64;
  c.alpha_strategy = rl::AlphaStrategy::kAuto;
  Rng init(5), noise(105);
  rl::Sac sac(9, rl::ActionBox::symmetric(3, 1.0), c, init);
  const rl::Batch b = randomBatch(64, 9, 3, 11);
  for (int u = 0; u < updates; ++u) sac.update(b.view(), noise);
  std::vector<float> s(sac.actorParameters(), sac.actorParameters() + sac.actorParamCount());
  s.insert(s.end(), sac.critics().params(), sac.critics().params() + sac.critics().totalParamCount());
  s.push_back(static_cast<float>(sac.alpha()));
  return s;
}

TEST(GemmRegistry, ATestBackendComputesWhatOpenBlasComputes) {
  registerEigenBackend();
  GemmConfig eigen;
  eigen.backend = "test_eigen";
  const Mlp net(9, {32, 32}, 3);
  MlpWorkspace<float> ws(net, 64, eigen);
  ASSERT_NE(ws.kernels(), nullptr);
  EXPECT_EQ(ws.kernels()->describe().rfind("test_eigen", 0), 0u);

  const int64_t calls_before = g_calls.load();
  const std::vector<float> on_eigen = trainedSac(eigen, 5);
  EXPECT_GT(g_calls.load(), calls_before);  // its kernels ran
  const std::vector<float> on_blas = trainedSac(GemmConfig{}, 5);
  ASSERT_EQ(on_eigen.size(), on_blas.size());
  // the same products in another summation order: float rounding apart, not more
  double worst = 0, scale = 0;
  for (size_t i = 0; i < on_blas.size(); ++i) {
    ASSERT_TRUE(std::isfinite(on_eigen[i])) << i;
    worst = std::max(worst, std::abs(static_cast<double>(on_eigen[i]) - on_blas[i]));
    scale = std::max(scale, std::abs(static_cast<double>(on_blas[i])));
  }
  EXPECT_LT(worst, 1e-4 * scale) << "worst difference " << worst << " at parameter scale " << scale;
}

TEST(GemmRegistry, ARunNamesTheTestBackendAndTrainsOnIt) {
  registerEigenBackend();
  algo::TrainerConfig c = algo::TrainerConfig::defaults("sac", "reference_code");
  c.gemm_backend = "test_eigen";
  c.hidden = {16, 16};
  c.budget = 600;
  c.warmup_steps = 100;
  c.learning_starts = 64;
  c.batch_size = 32;
  c.eval_every = 300;
  c.eval_episodes = 2;
  c.replay_capacity = 1000;
  EXPECT_NO_THROW(c.validate());
  EXPECT_EQ(algo::TrainerConfig::fromEntries(c.entries()).gemm_backend, "test_eigen");  // a checkpoint's entries
  algo::FakeEnvConfig f;
  f.episode_length = 50;
  algo::FakeEnv env(f);
  const int64_t calls_before = g_calls.load();
  auto t = algo::makeTrainer(c, env);
  while (!t->done()) t->runGeneration();
  EXPECT_GT(t->updates(), 0);
  EXPECT_GT(g_calls.load(), calls_before);  // the updates ran on the test backend
  ASSERT_FALSE(t->curve().empty());
  EXPECT_TRUE(std::isfinite(t->curve().back().return_mean));
}

}  // namespace
}  // namespace cemsac::nn
