// nn/gemm/backend.hpp: the oneDNN backend against OpenBLAS and exact products, in fp32 and bf16;
// its start-up check (and that the check catches a wrong kernel); reproducibility per backend,
// precision and thread count; one set of threads.
#include "cemsac/nn/gemm/backend.hpp"
#include "cemsac/nn/gemm/bf16.hpp"
#include "cemsac/nn/gemm/onednn.hpp"
#include "random_batch.hpp"

#include <dirent.h>
#include <gtest/gtest.h>
#include <algorithm>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "../bf16_support.hpp"
#include "cemsac/nn/mlp.hpp"
#include "cemsac/rl/sac.hpp"
#include "cemsac/rl/td3.hpp"
#include "cemsac/util/blas.hpp"
#include "cemsac/util/cpu.hpp"

namespace cemsac::nn {
namespace {

GemmConfig oneDnn(Precision p, int threads = 1) {
  GemmConfig c;
  c.backend = gemm_backend::kOneDnn;
  c.precision = p;
  c.threads = threads;
  return c;
}

TEST(GemmBackend, NamesParseAndResolve) {
  EXPECT_EQ(findGemmBackend("onednn").name, gemm_backend::kOneDnn);
  EXPECT_EQ(precisionFromString("bf16"), Precision::kBf16);
  EXPECT_THROW(findGemmBackend("mkl"), std::invalid_argument);
  EXPECT_THROW(precisionFromString("fp16"), std::invalid_argument);
  const std::vector<std::string> shipped = {"auto", "openblas", "onednn"};
  EXPECT_TRUE(std::equal(shipped.begin(), shipped.end(), gemmBackendNames().begin()));
  GemmConfig c;
  c.backend = "mkl";
  try {
    resolve(c);
    ADD_FAILURE() << "an unknown backend was resolved";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("openblas, onednn"), std::string::npos) << e.what();
  }
  c.backend = gemm_backend::kOpenBlas;
  c.precision = Precision::kBf16;
  EXPECT_THROW(resolve(c), std::invalid_argument);
  c.backend = gemm_backend::kAuto;
  if (bf16Unavailable().empty()) {
    EXPECT_EQ(resolve(c).backend, gemm_backend::kOneDnn);  // bf16 is oneDNN's only
  } else {
    EXPECT_THROW(resolve(c), std::invalid_argument);  // bf16Unavailable()'s text (next test)
  }
  c.precision = Precision::kFp32;
  // auto: oneDNN on its AVX-512 ISAs, OpenBLAS elsewhere (docs/training.md's backend table says why)
  const util::CpuFeatures& cpu = util::cpu();
  const bool onednn = cpu.onednn_avx512;
  EXPECT_EQ(resolve(c).backend, onednn ? gemm_backend::kOneDnn : gemm_backend::kOpenBlas) << util::cpuLabel();
  EXPECT_EQ(autoBackend(), resolve(c).backend);
  EXPECT_NE(autoBackendReason().find(autoBackend()), std::string::npos) << autoBackendReason();
  c.threads = 9;
  EXPECT_THROW(resolve(c), std::invalid_argument);
  // the default configuration is OpenBLAS fp32 (the behaviour before backends)
  EXPECT_EQ(GemmConfig{}.backend, gemm_backend::kOpenBlas);
  EXPECT_EQ(GemmConfig{}.precision, Precision::kFp32);
}

// What the project's CPU checks see agrees with oneDNN's own dispatch, under any ISA limit: the
// AVX-512 loops run only where oneDNN's ISA is an AVX-512 one, and bf16 is refused exactly where
// oneDNN has no AVX-512 ISA, with a text that names the CPU's flags, the ISA and the fix.
TEST(GemmBackend, CpuChecksFollowOneDnnsIsaAndLimit) {
  const util::CpuFeatures& cpu = util::cpu();
  std::printf("%s\n%s\n%s\n", util::cpuDescription().c_str(), util::cpuLabel().c_str(), autoBackendReason().c_str());
  EXPECT_NE(util::cpuLabel().find("cpu_family="), std::string::npos);
  EXPECT_NE(util::cpuLabel().find(cpu.avx512f ? "avx512f=1" : "avx512f=0"), std::string::npos);
  EXPECT_EQ(util::useAvx512(), cpu.avx512f && cpu.avx512bw && cpu.onednn_avx512);
  if (!cpu.avx512f) {
    EXPECT_FALSE(cpu.onednn_avx512) << cpu.onednn_isa;
    EXPECT_FALSE(cpu.avx512_bf16);
  }
  // a limit at or below AVX2 takes every AVX-512 path away, as it does oneDNN's
  const std::string limit = cpu.isa_limit;
  if (limit == "AVX2" || limit == "avx2" || limit == "AVX" || limit == "SSE41") {
    EXPECT_FALSE(cpu.onednn_avx512) << cpu.onednn_isa;
    EXPECT_FALSE(util::useAvx512());
    EXPECT_NE(util::cpuLabel().find("isa_limit=" + cpu.isa_limit_var + "=" + limit), std::string::npos);
  }
  const std::string& why = bf16Unavailable();
  EXPECT_EQ(why.empty(), cpu.onednn_avx512) << why;
  if (!why.empty()) {
    EXPECT_NE(why.find("precision = fp32"), std::string::npos) << why;
    EXPECT_NE(why.find("oneDNN ISA " + cpu.onednn_isa), std::string::npos) << why;
    EXPECT_NE(why.find(cpu.avx512f ? "limits oneDNN" : "lacks AVX-512 and AVX512_BF16"), std::string::npos) << why;
    EXPECT_NE(gemmSelfCheck(oneDnn(Precision::kBf16)), "");
    EXPECT_EQ(gemmSelfCheck(oneDnn(Precision::kBf16)), why);
    // a workspace asked for bf16 is refused with that text
    Mlp net(7, {16}, 3);
    try {
      MlpWorkspace<float> ws(net, 8, GemmConfig{gemm_backend::kOneDnn, Precision::kBf16, 1});
      ADD_FAILURE() << "a bf16 workspace was built without bf16 kernels";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), why);
    }
    // and kernels built past that check get oneDNN's refusal as a message naming shape and ISA
    try {
      makeMlpKernels(MlpShape{{7, 16, 3}, 0}, 8, GemmConfig{gemm_backend::kOneDnn, Precision::kBf16, 1});
      ADD_FAILURE() << "bf16 kernels were built without bf16 support";
    } catch (const std::runtime_error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("bf16 matmul (8 x 7) * (7 x 16), layer 0 of a 7-input network, rows [0, 8), forward"),
                std::string::npos)
          << m;
      EXPECT_NE(m.find("oneDNN ISA " + cpu.onednn_isa), std::string::npos) << m;
      EXPECT_NE(m.find("no kernel"), std::string::npos) << m;
    }
  }
}

TEST(GemmBackend, SelfChecksPassForEveryBackendAndPrecision) {
  GemmConfig blas;
  EXPECT_EQ(gemmSelfCheck(blas), "");
  EXPECT_EQ(gemmSelfCheck(oneDnn(Precision::kFp32)), "");
  blas.precision = Precision::kBf16;
  EXPECT_NE(gemmSelfCheck(blas).find("needs gemm_backend"), std::string::npos);
  CEMSAC_SKIP_WITHOUT_BF16();
  EXPECT_EQ(gemmSelfCheck(oneDnn(Precision::kBf16)), "");
}

// The bf16 check is tight enough to matter: the real bf16 product fails the fp32 tolerance, and
// a product whose inputs keep only 5 significant bits (2^-5 relative) fails the bf16 tolerance.
void bf16Real(util::blas::Trans ta, util::blas::Trans tb, int m, int n, int k, float alpha, const float* a, int lda,
              const float* b, int ldb, float beta, float* c, int ldc) {
  oneDnnSgemm(true, ta == util::blas::Trans::kYes, tb == util::blas::Trans::kYes, m, n, k, alpha, a, lda, b, ldb, beta,
              c, ldc);
}
void fiveBits(util::blas::Trans ta, util::blas::Trans tb, int m, int n, int k, float alpha, const float* a, int lda,
              const float* b, int ldb, float beta, float* c, int ldc) {
  auto cut = [](const float* src, size_t n) {
    std::vector<float> v(src, src + n);
    for (float& x : v) {
      uint32_t u;
      std::memcpy(&u, &x, 4);
      u &= 0xfffc0000u;  // sign, exponent, 4 stored + 1 implicit significant bits
      std::memcpy(&x, &u, 4);
    }
    return v;
  };
  const auto ac = cut(a, static_cast<size_t>(ta == util::blas::Trans::kNo ? m : k) * lda);
  const auto bc = cut(b, static_cast<size_t>(tb == util::blas::Trans::kNo ? k : n) * ldb);
  util::blas::gemm<float>(ta, tb, m, n, k, alpha, ac.data(), lda, bc.data(), ldb, beta, c, ldc);
}

TEST(GemmBackend, Bf16CheckToleranceIsTightEnoughToCatchACoarserProduct) {
  CEMSAC_SKIP_WITHOUT_BF16();
  EXPECT_EQ(util::blas::checkSgemm(&bf16Real, util::blas::kBf16Tolerance, util::blas::kBf16TolerancePerTerm), "");
  EXPECT_NE(util::blas::checkSgemm(&bf16Real), "");  // fp32's 1e-4
  const std::string coarse =
      util::blas::checkSgemm(&fiveBits, util::blas::kBf16Tolerance, util::blas::kBf16TolerancePerTerm, "five bits");
  EXPECT_NE(coarse.find("five bits"), std::string::npos) << coarse;
}

// --- networks ----------------------------------------------------------------------------------

struct NetCase {
  int in, out;
  std::vector<int> hidden;
  Activation act;
};

void fill(std::vector<float>& v, uint64_t seed, double lo = -1, double hi = 1) {
  Rng rng(seed);
  for (float& x : v) x = static_cast<float>(rng.uniform(lo, hi));
}

// forward output and backward (parameter gradient, input gradient of columns [2, 5)) of rows
// [r0, r1) with the workspace's backend
struct Result {
  std::vector<float> y, grad, dx;
};
Result run(const Mlp& net, MlpWorkspace<float>& ws, const std::vector<float>& p, const std::vector<float>& x,
           const std::vector<float>& dy, int r0, int r1) {
  Result res;
  net.forward(p.data(), x.data(), net.inputSize(), r0, r1, ws);
  const int O = net.outputSize();
  res.y.assign(ws.output() + static_cast<size_t>(r0) * O, ws.output() + static_cast<size_t>(r1) * O);
  std::copy(dy.begin() + static_cast<size_t>(r0) * O, dy.begin() + static_cast<size_t>(r1) * O,
            ws.outputGrad() + static_cast<size_t>(r0) * O);
  res.grad.assign(net.paramCount(), 0.0f);
  res.dx.assign(static_cast<size_t>(ws.maxRows()) * 3, 0.0f);
  net.backward(p.data(), x.data(), net.inputSize(), r0, r1, ws, res.grad.data(), res.dx.data(), 3, 2, 3);
  return res;
}

double maxRelDiff(const std::vector<float>& a, const std::vector<float>& b) {
  double scale = 0, worst = 0;
  for (float v : b) scale = std::max(scale, std::fabs(double(v)));
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::fabs(double(a[i]) - b[i]));
  return worst / (scale + 1e-30);
}

TEST(GemmBackend, OneDnnFp32MatchesOpenBlasOnEveryPlannedRangeAndActivation) {
  const int rows = 64;
  for (const NetCase& nc : {NetCase{14, 1, {32, 32}, Activation::kRelu}, NetCase{11, 6, {48, 40}, Activation::kTanh},
                            NetCase{9, 4, {24}, Activation::kLeakyRelu}}) {
    Mlp net(nc.in, nc.hidden, nc.out, nc.act);
    std::vector<float> p(net.paramCount()), x(static_cast<size_t>(rows) * nc.in),
        dy(static_cast<size_t>(rows) * nc.out);
    fill(p, 1, -0.3, 0.3);
    fill(x, 2);
    fill(dy, 3);
    MlpWorkspace<float> wb(net, rows, GemmConfig{});
    MlpWorkspace<float> wd(net, rows, oneDnn(Precision::kFp32, 2));
    // the input-gradient columns run() asks for, declared: that product alone (a critic's way)
    MlpWorkspace<float> wc(net, rows, oneDnn(Precision::kFp32, 2), 2, 3);
    ASSERT_NE(wd.kernels(), nullptr);
    EXPECT_EQ(wd.kernels()->describe().find("ref"), std::string::npos) << wd.kernels()->describe();
    EXPECT_EQ(wc.kernels()->describe().find("ref"), std::string::npos) << wc.kernels()->describe();
    for (auto [r0, r1] : {std::pair{0, rows}, std::pair{0, rows / 2}, std::pair{rows / 2, rows}, std::pair{3, 17}}) {
      const Result a = run(net, wb, p, x, dy, r0, r1), b = run(net, wd, p, x, dy, r0, r1);
      EXPECT_LT(maxRelDiff(b.y, a.y), 1e-5) << r0 << " " << r1;
      EXPECT_LT(maxRelDiff(b.grad, a.grad), 1e-5) << r0 << " " << r1;
      EXPECT_LT(maxRelDiff(b.dx, a.dx), 1e-5) << r0 << " " << r1;
      const Result c = run(net, wc, p, x, dy, r0, r1);
      EXPECT_EQ(c.y, b.y) << r0 << " " << r1;
      EXPECT_LT(maxRelDiff(c.grad, a.grad), 1e-5) << r0 << " " << r1;
      EXPECT_LT(maxRelDiff(c.dx, a.dx), 1e-5) << r0 << " " << r1;
    }
    EXPECT_THROW(MlpWorkspace<float>(net, rows, oneDnn(Precision::kFp32, 2), nc.in - 1, 2), std::invalid_argument);
    // a copy has its own primitives and computes the same
    MlpWorkspace<float> copy(wd);
    const Result a = run(net, wd, p, x, dy, 0, rows), c = run(net, copy, p, x, dy, 0, rows);
    EXPECT_EQ(std::memcmp(a.grad.data(), c.grad.data(), a.grad.size() * 4), 0);
  }
}

// bf16 on one linear layer against the exact (double) product of the fp32 values. Bound, per
// element, relative to the size of the terms summed (S = sum_p |u_p v_p|, plus |b| in forward):
// each input rounded to bf16 is off by at most 2^-8 (relative), a product of two by 2^-7 + 2^-16,
// and the fp32 sum of K terms adds at most K 2^-24: |err| <= (2^-7 + 2^-16 + (K + 2) 2^-24) S.
TEST(GemmBackend, Bf16LayerIsWithinTheBf16BoundOfTheExactProduct) {
  CEMSAC_SKIP_WITHOUT_BF16();
  const int rows = 32, in = 40, out = 24;
  Mlp net(in, {}, out);
  std::vector<float> p(net.paramCount()), x(rows * in), dy(rows * out);
  fill(p, 4);
  fill(x, 5);
  fill(dy, 6);
  MlpWorkspace<float> ws(net, rows, oneDnn(Precision::kBf16));
  const Result r = run(net, ws, p, x, dy, 0, rows);
  const float* w = p.data() + net.weightOffset(0);
  const float* b = p.data() + net.biasOffset(0);
  auto bound = [](int k) { return 1.0 / 128 + 1.0 / 65536 + (k + 2) / 16777216.0; };
  double worst_fwd = 0, worst_dw = 0;
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < out; ++j) {
      double s = b[j], sc = std::fabs(b[j]);
      for (int k = 0; k < in; ++k) {
        s += double(x[i * in + k]) * w[j * in + k];
        sc += std::fabs(double(x[i * in + k]) * w[j * in + k]);
      }
      worst_fwd = std::max(worst_fwd, std::fabs(r.y[i * out + j] - s) / sc);
    }
  }
  for (int j = 0; j < out; ++j) {
    for (int k = 0; k < in; ++k) {
      double s = 0, sc = 0;
      for (int i = 0; i < rows; ++i) {
        s += double(dy[i * out + j]) * x[i * in + k];
        sc += std::fabs(double(dy[i * out + j]) * x[i * in + k]);
      }
      worst_dw = std::max(worst_dw, std::fabs(r.grad[net.weightOffset(0) + j * in + k] - s) / sc);
    }
  }
  EXPECT_LE(worst_fwd, bound(in));
  EXPECT_LE(worst_dw, bound(rows));
  // and it is bf16, not fp32: the error is far above fp32's rounding
  EXPECT_GT(std::max(worst_fwd, worst_dw), 1e-4);
}

// The conversion the bf16 kernels use, on the cases where rounding is decided: ties go to the
// even neighbour, carries propagate into the exponent (to infinity at the top), NaNs stay quiet
// NaNs, denormals are rounded (not flushed); and the AVX-512 build gives the generic build's bits
// on every one of 2^20 patterns spread over all exponents.
TEST(GemmBackend, Bf16RoundingIsNearestEvenAndTheVectorisedLoopAgrees) {
  const std::vector<std::pair<uint32_t, uint16_t>> cases = {
      {0x3f800000u, 0x3f80},                         // 1
      {0x3f808000u, 0x3f80},                         // 1 + 2^-8: a tie, to the even 0x3f80
      {0x3f818000u, 0x3f82},                         // a tie, to the even 0x3f82
      {0x3f808001u, 0x3f81},                         // just above the tie
      {0x3f80ffffu, 0x3f81}, {0xbf808000u, 0xbf80},  // negative tie
      {0x3fffffffu, 0x4000},                         // the carry moves into the exponent
      {0x7f7fffffu, 0x7f80},                         // the largest float rounds to infinity
      {0x7f800000u, 0x7f80},                         // +inf
      {0xff800000u, 0xff80},                         // -inf
      {0x7fc00000u, 0x7fc0},                         // quiet NaN
      {0x7f800001u, 0x7fc0},                         // signalling NaN becomes quiet, not infinity
      {0xffffffffu, 0xffff},                         // NaN with every payload bit
      {0x00000001u, 0x0000},                         // the smallest denormal rounds to zero
      {0x00018000u, 0x0002},                         // a denormal tie, to even
      {0x00008001u, 0x0001},                         // a denormal above the tie: kept, not flushed
      {0x80000000u, 0x8000},                         // -0
  };
  std::vector<float> src(cases.size());
  for (size_t i = 0; i < cases.size(); ++i) std::memcpy(&src[i], &cases[i].first, sizeof(float));
  for (bool vectorised : {false, true}) {
    std::vector<uint16_t> dst(cases.size());
    roundToBf16(src.data(), dst.data(), src.size(), vectorised);
    for (size_t i = 0; i < cases.size(); ++i) {
      EXPECT_EQ(dst[i], cases[i].second) << std::hex << "0x" << cases[i].first << (vectorised ? " (vectorised)" : "");
    }
  }
  // every exponent, many mantissas; an odd length so the vector loop has a tail
  const size_t n = (size_t(1) << 20) + 7;
  std::vector<float> all(n);
  uint32_t u = 0x9e3779b9u;
  for (size_t i = 0; i < n; ++i) {
    u = u * 1664525u + 1013904223u;
    std::memcpy(&all[i], &u, sizeof(float));
  }
  std::vector<uint16_t> generic(n), vec(n);
  roundToBf16(all.data(), generic.data(), n, false);
  roundToBf16(all.data(), vec.data(), n, true);
  EXPECT_EQ(generic, vec);
}

// --- SAC updates ------------------------------------------------------------------------------

using test::randomBatch;

// An agent's parameters (actor, both critics) and alpha, for bitwise comparisons.
std::vector<float> sacState(const rl::Sac& sac) {
  std::vector<float> s(sac.actorParameters(), sac.actorParameters() + sac.actorParamCount());
  s.insert(s.end(), sac.critics().params(), sac.critics().params() + sac.critics().totalParamCount());
  s.push_back(static_cast<float>(sac.alpha()));
  return s;
}

// keep_rounded = false: the critics hand out write access first (nothing is written), so they
// stop keeping their bf16 rounding and the layers round the weights at every forward.
std::vector<float> trainedState(const GemmConfig& g, int threads, int updates, uint64_t seed = 1,
                                bool keep_rounded = true) {
  rl::SacConfig c;
  c.gemm = g;
  c.hidden = {64, 64};
  c.batch_size = 64;
  c.threads = threads;
  c.alpha_strategy = rl::AlphaStrategy::kAuto;
  Rng init(seed), noise(seed + 100);
  rl::Sac sac(11, rl::ActionBox::symmetric(3, 1.0), c, init);
  if (!keep_rounded) sac.critics().mutableParams();
  EXPECT_EQ(sac.critics().keepsRoundedWeights(), keep_rounded && g.precision == Precision::kBf16);
  const rl::Batch b = randomBatch(64, 11, 3, 7);
  for (int u = 0; u < updates; ++u) sac.update(b.view(), noise);
  return sacState(sac);
}

TEST(GemmBackend, EachBackendPrecisionAndThreadCountIsBitReproducible) {
  GemmConfig blas;
  const std::vector<float> ref = trainedState(blas, 1, 10);
  std::vector<Precision> precisions{Precision::kFp32};
  if (bf16Unavailable().empty()) {
    precisions.push_back(Precision::kBf16);
  } else {
    std::printf("bf16 left out: %s\n", bf16Unavailable().c_str());
  }
  for (Precision p : precisions) {
    for (int threads : {1, 2}) {
      const GemmConfig g = oneDnn(p, threads);
      const std::vector<float> a = trainedState(g, threads, 10), b = trainedState(g, threads, 10);
      ASSERT_EQ(a.size(), ref.size());
      EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * 4), 0) << toString(p) << " " << threads;
      // another path than OpenBLAS's, and close to it: fp32 up to summation order; bf16 within
      // what Adam allows two runs to drift apart: a step moves a parameter by about lr (1e-3)
      // whatever the gradient's size, so a parameter whose small gradient differs in sign can
      // differ by up to 2 lr per update (2e-2 over 10), not more
      EXPECT_NE(std::memcmp(a.data(), ref.data(), a.size() * 4), 0) << toString(p) << " " << threads;
      double worst = 0;
      for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::fabs(double(a[i]) - ref[i]));
      EXPECT_LT(worst, p == Precision::kFp32 ? 1e-4 : 2 * 1e-3 * 10) << toString(p) << " " << threads;
    }
  }
  // the OpenBLAS path is the networks' unchanged code: the default and an explicit one agree bitwise
  const std::vector<float> again = trainedState(blas, 1, 10);
  EXPECT_EQ(std::memcmp(again.data(), ref.data(), ref.size() * 4), 0);
}

// The backend is each network's own (its workspaces take it explicitly, nothing process-wide):
// two networks of one architecture, and two agents, in one process run on different backends,
// each updating to exactly the bits it reaches alone.
TEST(GemmBackend, TwoNetworksInOneProcessUseTheirOwnBackends) {
  const Mlp net(11, {64, 64}, 3);
  MlpWorkspace<float> on_blas(net, 64), on_dnn(net, 64, oneDnn(Precision::kFp32));
  EXPECT_EQ(on_blas.kernels(), nullptr);  // the networks' OpenBLAS code
  ASSERT_NE(on_dnn.kernels(), nullptr);
  EXPECT_NE(on_dnn.kernels()->describe().find("onednn"), std::string::npos) << on_dnn.kernels()->describe();

  const std::vector<float> blas_alone = trainedState(GemmConfig{}, 1, 10);
  const std::vector<float> dnn_alone = trainedState(oneDnn(Precision::kFp32), 1, 10);
  rl::SacConfig c;
  c.hidden = {64, 64};
  c.batch_size = 64;
  c.alpha_strategy = rl::AlphaStrategy::kAuto;
  rl::SacConfig c_dnn = c;
  c_dnn.gemm = oneDnn(Precision::kFp32);
  Rng init_a(1), noise_a(101), init_b(1), noise_b(101);
  rl::Sac a(11, rl::ActionBox::symmetric(3, 1.0), c, init_a);
  rl::Sac b(11, rl::ActionBox::symmetric(3, 1.0), c_dnn, init_b);
  const rl::Batch batch = randomBatch(64, 11, 3, 7);
  for (int u = 0; u < 10; ++u) {  // interleaved: neither agent's updates see the other's backend
    a.update(batch.view(), noise_a);
    b.update(batch.view(), noise_b);
  }
  const std::vector<float> sa = sacState(a), sb = sacState(b);
  ASSERT_EQ(sa.size(), blas_alone.size());
  ASSERT_EQ(sb.size(), dnn_alone.size());
  EXPECT_EQ(std::memcmp(sa.data(), blas_alone.data(), sa.size() * 4), 0);
  EXPECT_EQ(std::memcmp(sb.data(), dnn_alone.data(), sb.size() * 4), 0);
  EXPECT_NE(std::memcmp(sa.data(), sb.data(), sa.size() * 4), 0);  // two paths, not one
}

std::vector<float> trainedTd3State(const GemmConfig& g, int threads, int updates, bool keep_rounded) {
  rl::Td3Config c;
  c.gemm = g;
  c.hidden = {64, 64};
  c.batch_size = 64;
  c.threads = threads;
  Rng init(3), noise(4);
  rl::Td3 td3(11, rl::ActionBox::symmetric(3, 1.0), c, init);
  if (!keep_rounded) td3.critics().mutableTargetParams();
  EXPECT_EQ(td3.critics().keepsRoundedWeights(), keep_rounded && g.precision == Precision::kBf16);
  const rl::Batch b = randomBatch(64, 11, 3, 9);
  for (int u = 0; u < updates; ++u) {
    td3.updateCritic(b.view(), noise);
    if (u % 2) td3.updateActor(b.view());
  }
  std::vector<float> s(td3.actorParameters(), td3.actorParameters() + td3.actorParamCount());
  s.insert(s.end(), td3.critics().params(), td3.critics().params() + td3.critics().totalParamCount());
  s.insert(s.end(), td3.critics().targetParams(), td3.critics().targetParams() + td3.critics().totalParamCount());
  return s;
}

// bf16 critics round each weight version once (in the optimiser's pass and at every other write,
// rl/critic.hpp) and the forwards take that rounding: the same bits as the layers rounding the
// weights themselves at every forward, for SAC and TD3, on 1 thread, 2 (a critic per thread) and
// 3 (row blocks, the step split across both critics' ranges).
TEST(GemmBackend, Bf16CriticsKeptRoundingGivesTheBitsOfRoundingInTheLayers) {
  CEMSAC_SKIP_WITHOUT_BF16();
  for (int threads : {1, 2, 3}) {
    const GemmConfig g = oneDnn(Precision::kBf16, threads);
    const std::vector<float> kept = trainedState(g, threads, 12, 1, true), per = trainedState(g, threads, 12, 1, false);
    ASSERT_EQ(kept.size(), per.size());
    EXPECT_EQ(std::memcmp(kept.data(), per.data(), kept.size() * 4), 0) << "sac, threads " << threads;
    const std::vector<float> tk = trainedTd3State(g, threads, 12, true), tp = trainedTd3State(g, threads, 12, false);
    ASSERT_EQ(tk.size(), tp.size());
    EXPECT_EQ(std::memcmp(tk.data(), tp.data(), tk.size() * 4), 0) << "td3, threads " << threads;
  }
  // fp32 workspaces keep nothing
  trainedState(oneDnn(Precision::kFp32, 1), 1, 1, 1, true);
}

int threadCount() {
  int n = 0;
  if (DIR* d = opendir("/proc/self/task")) {
    while (dirent* e = readdir(d)) n += e->d_name[0] != '.';
    closedir(d);
  }
  return n;
}

// oneDNN runs on OpenMP; the update's threads must each run single-threaded kernels and no
// OpenMP team may appear (it would spin against the ThreadTeam).
TEST(GemmBackend, TwoThreadOneDnnUpdatesStartNoOtherThreads) {
  rl::SacConfig c;
  c.gemm = oneDnn(Precision::kFp32, 2);
  c.hidden = {64, 64};
  c.batch_size = 64;
  c.threads = 2;
  Rng init(1), noise(2);
  rl::Sac sac(11, rl::ActionBox::symmetric(3, 1.0), c, init);
  const rl::Batch b = randomBatch(64, 11, 3, 7);
  const int before = threadCount();
  for (int u = 0; u < 3; ++u) sac.update(b.view(), noise);
  EXPECT_EQ(threadCount(), before);
}

}  // namespace
}  // namespace cemsac::nn
