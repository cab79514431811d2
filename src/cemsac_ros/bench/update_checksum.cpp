// update_checksum: FNV-1a checksums of TD3's and SAC's parameters after 30 updates on a fixed
// batch, in float and double, on 1 and 2 threads, with the process's default GEMM backend
// (OpenBLAS; --onednn for oneDNN fp32, --bf16 for oneDNN bf16: double stays on OpenBLAS). Two builds that print the
// same lines compute the same bits: the check behind "a refactor keeps every bit" (docs/learning_core.md).
//   rosrun cemsac_ros update_checksum [--onednn | --bf16]
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "cemsac/nn/gemm/backend.hpp"
#include "cemsac/nn/gemm/onednn.hpp"
#include "cemsac/rl/batch.hpp"
#include "cemsac/rl/sac.hpp"
#include "cemsac/rl/td3.hpp"
#include "cemsac/util/cpu.hpp"
using namespace cemsac;

namespace {

template <class S>
rl::BatchT<S> batch(int n, int obs, int act, uint64_t seed) {
  rl::BatchT<S> b(n, obs, act);
  b.size = n;
  Rng rng(seed);
  for (auto& v : b.obs) v = S(rng.uniform(-1, 1));
  for (auto& v : b.next_obs) v = S(rng.uniform(-1, 1));
  for (auto& v : b.act) v = S(rng.uniform(-0.9, 0.9));
  for (auto& v : b.reward) v = S(rng.normal());
  for (int i = 0; i < n; ++i) b.terminated[i] = i % 7 == 0 ? S(1) : S(0);
  return b;
}
template <class T>
uint64_t h(const T* p, size_t n, uint64_t x) {
  const unsigned char* c = (const unsigned char*)p;
  for (size_t i = 0; i < n * sizeof(T); ++i) {
    x ^= c[i];
    x *= 0x100000001b3ULL;
  }
  return x;
}
template <class S>
void run(const nn::GemmConfig& gemm, int threads) {
  const auto b = batch<S>(64, 11, 3, 7);
  {
    rl::Td3Config c;
    c.hidden = {32, 32};
    c.batch_size = 64;
    c.threads = threads;
    c.gemm = gemm;  // float only: double always runs on OpenBLAS
    Rng init(1), noise(2);
    rl::Td3T<S> t(11, rl::ActionBox::symmetric(3, 1.0), c, init);
    for (int u = 0; u < 30; ++u) {
      t.updateCritic(b.view(), noise);
      if (u % 2) t.updateActor(b.view());
    }
    uint64_t x = h(t.actorParameters(), t.actorParamCount(), 0xcbf29ce484222325ULL);
    x = h(t.critics().params(), t.critics().totalParamCount(), x);
    std::printf("td3 %s threads=%d %016llx\n", sizeof(S) == 4 ? "float" : "double", threads, (unsigned long long)x);
  }
  {
    rl::SacConfig c;
    c.hidden = {32, 32};
    c.batch_size = 64;
    c.threads = threads;
    c.gemm = gemm;  // float only: double always runs on OpenBLAS
    c.alpha_strategy = rl::AlphaStrategy::kAuto;
    Rng init(1), noise(2);
    rl::SacT<S> t(11, rl::ActionBox::symmetric(3, 1.0), c, init);
    for (int u = 0; u < 30; ++u) t.update(b.view(), noise);
    uint64_t x = h(t.actorParameters(), t.actorParamCount(), 0xcbf29ce484222325ULL);
    std::printf("sac %s threads=%d %016llx alpha=%.17g\n", sizeof(S) == 4 ? "float" : "double", threads,
                (unsigned long long)x, t.alpha());
  }
}
}  // namespace

int main(int argc, char** argv) {
  nn::GemmConfig g;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--onednn") == 0) {
      g.backend = nn::gemm_backend::kOneDnn;
    } else if (std::strcmp(argv[i], "--bf16") == 0) {
      g.backend = nn::gemm_backend::kOneDnn;
      g.precision = nn::Precision::kBf16;
    } else {
      std::fprintf(stderr, "usage: update_checksum [--onednn | --bf16]\n");
      return 2;
    }
  }
  // a backend this machine cannot run (bf16 without AVX-512) is one line, not a crash: its
  // checksums exist only where it runs, and two builds are compared on the same machine
  if (g.precision == nn::Precision::kBf16 && !nn::bf16Unavailable().empty()) {
    std::printf("# skipped --bf16: %s\n", nn::bf16Unavailable().c_str());
    return 0;
  }
  std::printf("# %s\n", util::cpuLabel().c_str());
  for (int th : {1, 2}) {
    g.threads = th;
    const nn::GemmConfig resolved = nn::resolve(g);
    run<float>(resolved, th);
    run<double>(resolved, th);
  }
  return 0;
}
