// No heap allocation inside an update (rl/sac.hpp, rl/td3.hpp), a replay-buffer sample or a
// policy action, counted by replacing malloc & co for this whole process (so operator new,
// Eigen, libstdc++ and OpenBLAS are all seen), with the counter armed only around the calls.
// Its own executable: the replacement must not leak into the other tests.
// oneDNN path: oneDNN 2.6's primitive execute builds a small argument map of its own per call
// (nn/gemm/backend.hpp, "Allocation"); those blocks are counted apart (nn::inLibraryCall()), so
// the test still proves that our code allocates nothing and that the update did run oneDNN.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdio>
#include <vector>

#include "cemsac/nn/adam.hpp"
#include "cemsac/nn/gemm/backend.hpp"
#include "cemsac/nn/gemm/onednn.hpp"
#include "cemsac/nn/mlp.hpp"
#include "cemsac/rl/deterministic_actor.hpp"
#include "cemsac/rl/gaussian_actor.hpp"
#include "cemsac/rl/replay_buffer.hpp"
#include "cemsac/rl/sac.hpp"
#include "cemsac/rl/td3.hpp"

extern "C" {
void* __libc_malloc(size_t);
void __libc_free(void*);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
}

namespace {
std::atomic<long> g_allocations{0};
std::atomic<long> g_library_allocations{0};
std::atomic<bool> g_armed{false};
inline void count() {
  if (!g_armed.load(std::memory_order_relaxed)) return;
  if (cemsac::nn::inLibraryCall()) {
    g_library_allocations.fetch_add(1, std::memory_order_relaxed);
  } else {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  }
}
}  // namespace

extern "C" {
void* malloc(size_t n) {
  count();
  return __libc_malloc(n);
}
void free(void* p) { __libc_free(p); }
void* calloc(size_t n, size_t s) {
  count();
  return __libc_calloc(n, s);
}
void* realloc(void* p, size_t n) {
  count();
  return __libc_realloc(p, n);
}
void* memalign(size_t a, size_t n) {
  count();
  return __libc_memalign(a, n);
}
void* aligned_alloc(size_t a, size_t n) {
  count();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, size_t a, size_t n) {
  count();
  void* p = __libc_memalign(a, n);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}

namespace cemsac::rl {
namespace {

// Counts allocations made while f runs.
template <class F>
long allocationsDuring(F&& f) {
  g_allocations.store(0);
  g_library_allocations.store(0);
  g_armed.store(true);
  f();
  g_armed.store(false);
  return g_allocations.load();
}

Batch randomBatch(int n, int obs, int act) {
  Batch b(n, obs, act);
  b.size = n;
  Rng rng(1);
  for (auto& v : b.obs) v = static_cast<float>(rng.uniform(-1, 1));
  for (auto& v : b.next_obs) v = static_cast<float>(rng.uniform(-1, 1));
  for (auto& v : b.act) v = static_cast<float>(rng.uniform(-0.4, 0.4));
  for (auto& v : b.reward) v = static_cast<float>(rng.normal());
  for (int i = 0; i < n; ++i) b.terminated[i] = i % 5 == 0 ? 1.0f : 0.0f;
  return b;
}

TEST(NoAllocation, CounterWorks) {
  EXPECT_GT(allocationsDuring([] { std::vector<int> v(100); }), 0);
}

TEST(NoAllocation, SacUpdateFromTheFirstCall) {
  for (int threads : {1, 2}) {
    SacConfig c;
    c.hidden = {64, 64};
    c.batch_size = 64;
    c.threads = threads;
    c.alpha_strategy = AlphaStrategy::kAuto;
    Rng init(1), rng(2);
    Sac sac(17, ActionBox::symmetric(6, 0.4), c, init);
    const Batch b = randomBatch(64, 17, 6);
    const Batch small = randomBatch(10, 17, 6);
    EXPECT_EQ(allocationsDuring([&] {
                for (int u = 0; u < 5; ++u) sac.update(b.view(), rng);
                sac.update(small.view(), rng);
              }),
              0)
        << threads << " threads";
  }
}

// The same update on oneDNN, fp32 and bf16 (where the CPU runs it), 1 and 2 threads (primitives
// for the 2-thread split built with the networks): nothing allocated by our code; oneDNN itself
// ran (its allocations were counted apart) and allocated at most what its kernel path does.
// Two paths, told apart by the implementation oneDNN chose (printed):
// - brgemm (AVX-512 ISAs): the argument map of each execute, 6 to 8 blocks per matmul;
// - gemm:jit (oneDNN 2.6's f32 matmul on AVX2 with gemm_backend: onednn; auto keeps OpenBLAS on
//   AVX2, which SacUpdateFromTheFirstCall covers): in a process's first calls its GEMM driver
//   generates its JIT code
//   (measured: about 24,000 blocks over the first 5 updates), and after that it allocates what
//   brgemm does. So both paths are held to the argument maps once the kernels exist.
TEST(NoAllocation, SacUpdateOnOneDnnFromTheFirstCall) {
  std::vector<nn::Precision> precisions{nn::Precision::kFp32};
  if (nn::bf16Unavailable().empty()) {
    precisions.push_back(nn::Precision::kBf16);
  } else {
    std::printf("bf16 left out: %s\n", nn::bf16Unavailable().c_str());
  }
  for (nn::Precision p : precisions) {
    for (int threads : {1, 2}) {
      nn::GemmConfig g;
      g.backend = nn::gemm_backend::kOneDnn;
      g.precision = p;
      g.threads = threads;
      SacConfig c;
      c.gemm = g;
      c.hidden = {64, 64};
      c.batch_size = 64;
      c.threads = threads;
      c.alpha_strategy = AlphaStrategy::kAuto;
      Rng init(1), rng(2);
      Sac sac(17, ActionBox::symmetric(6, 0.4), c, init);
      const Batch b = randomBatch(64, 17, 6);
      const Batch small = randomBatch(10, 17, 6);  // an unplanned row count: OpenBLAS for that update
      const long ours = allocationsDuring([&] {
        for (int u = 0; u < 5; ++u) sac.update(b.view(), rng);
        sac.update(small.view(), rng);
      });
      const long library = g_library_allocations.load();
      EXPECT_EQ(ours, 0) << nn::toString(p) << " " << threads << " threads";
      // once the kernels exist (gemm:jit generates its code in the first calls of a process)
      EXPECT_EQ(allocationsDuring([&] {
                  for (int u = 0; u < 5; ++u) sac.update(b.view(), rng);
                }),
                0);
      const long steady = g_library_allocations.load();
      // the kernels a critic-sized layer stack gets with this configuration
      const nn::Mlp probe(17 + 6, c.hidden, 1);
      const nn::MlpWorkspace<float> probe_ws(probe, c.batch_size, g);
      const std::string impl = probe_ws.kernels()->describe();
      const bool brgemm = impl.find("brg") != std::string::npos;
      // one update runs about 30 matmuls (actor 8 per pass, critics 6)
      EXPECT_GT(library, 0) << "oneDNN did not run";
      EXPECT_LE(library, 5 * 40 * (brgemm ? 10 : 200)) << library << " on " << impl;
      EXPECT_LE(steady, 5 * 40 * 10) << steady << " on " << impl;
      std::printf(
          "%s, %d threads, %s path (%s): oneDNN's own blocks over the first 5 updates: %ld, over the next 5: %ld\n",
          nn::toString(p), threads, brgemm ? "brgemm" : "gemm:jit", impl.c_str(), library, steady);
    }
  }
}

TEST(NoAllocation, Td3Updates) {
  for (int threads : {1, 2}) {
    Td3Config c;
    c.hidden = {64, 64};
    c.threads = threads;
    Rng init(1), rng(2);
    Td3 td3(17, ActionBox::symmetric(6, 0.4), c, init);
    const Batch b = randomBatch(100, 17, 6);
    std::vector<float> genome(td3.actorParamCount(), 0.01f);
    EXPECT_EQ(allocationsDuring([&] {
                for (int u = 0; u < 3; ++u) {
                  td3.updateCritic(b.view(), rng);
                  td3.updateActor(b.view());
                }
                td3.setActorParameters(genome.data());
                td3.resetActorOptimizer();
              }),
              0)
        << threads << " threads";
  }
}

// The network paths the agents above do not all take: tanh and leaky ReLU masks, a single
// width-1 layer (the outer-product input gradient), row ranges, Adam with three gradient slots.
TEST(NoAllocation, NetworkPathsAndAdamSlots) {
  for (nn::Activation act : {nn::Activation::kTanh, nn::Activation::kLeakyRelu}) {
    for (const std::vector<int>& hidden : {std::vector<int>{32, 1, 16}, std::vector<int>{}}) {
      nn::Mlp net(5, hidden, 1, act);
      std::vector<float> p(net.paramCount()), g(net.paramCount()), x(8 * 5, 0.5f), dx(8 * 5);
      Rng init(6);
      net.initialize(p.data(), nn::Init::kTorchDefault, init);
      nn::MlpWorkspace<float> ws(net, 8);
      std::fill(ws.outputGrad(), ws.outputGrad() + 8, 1.0f);
      EXPECT_EQ(allocationsDuring([&] {
                  net.forward(p.data(), x.data(), 5, 2, 8, ws);
                  net.backward(p.data(), x.data(), 5, 2, 8, ws, g.data(), dx.data(), 5, 1, 3);
                }),
                0)
          << nn::toString(act) << ", " << hidden.size() << " hidden layers";
    }
  }
  nn::Adam adam(2000, nn::AdamConfig());
  std::vector<float> p(2000), ga(2000, 0.1f), gb(2000, 0.2f), gc(2000, -0.3f);
  const float* gs[3] = {ga.data(), gb.data(), gc.data()};
  EXPECT_EQ(allocationsDuring([&] {
              adam.beginStep();
              adam.applyRange(p.data(), gs, 3, 0, 2000);
            }),
            0);
}

TEST(NoAllocation, ReplaySampleAndPolicies) {
  ReplayBuffer buf(11, 3, ReplayConfig{1000});
  std::vector<double> o(11, 0.1), a(3, 0.2);
  for (int i = 0; i < 100; ++i) buf.add(o.data(), a.data(), 1.0, o.data(), false, i % 10 == 9);
  Batch batch(256, 11, 3);
  Rng rng(3);
  EXPECT_EQ(allocationsDuring([&] { buf.sample(rng, 256, batch); }), 0);

  GaussianActor ga(11, ActionBox::symmetric(3, 1.0), {64, 64});
  DeterministicActor da(11, ActionBox::symmetric(3, 1.0), {64, 64});
  std::vector<float> pg(ga.paramCount()), pd(da.paramCount());
  Rng init(4);
  ga.initialize(pg.data(), nn::Init::kTorchDefault, init);
  da.initialize(pd.data(), nn::Init::kTorchDefault, init);
  GaussianPolicy gp(ga, pg.data());
  DeterministicPolicy dp(da, pd.data());
  std::vector<double> act(3);
  EXPECT_EQ(allocationsDuring([&] {
              for (int i = 0; i < 10; ++i) {
                gp.act(o.data(), act.data(), rng);
                gp.actDeterministic(pg.data(), o.data(), act.data());
                dp.act(o.data(), act.data());
              }
            }),
            0);
}

}  // namespace
}  // namespace cemsac::rl
