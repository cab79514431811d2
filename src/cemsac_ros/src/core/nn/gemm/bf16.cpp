// bf16 rounding (nn/gemm/bf16.hpp): one integer loop, built twice, generic and for AVX-512.
#include "cemsac/nn/gemm/bf16.hpp"

#include "cemsac/util/cpu.hpp"

namespace cemsac::nn {
namespace {

// fp32 -> bf16, round to nearest even (NaN stays a quiet NaN); branch-free so it vectorises.
// Integer arithmetic only, so every build below gives the same bits (the AVX512_BF16
// instruction vcvtneps2bf16 would be faster still but flushes denormal inputs to zero).
[[gnu::always_inline]] inline void toBf16Loop(const float* __restrict src, uint16_t* __restrict dst, size_t n) {
  for (size_t i = 0; i < n; ++i) dst[i] = toBf16Bits(src[i]);
}

// The same loop compiled for AVX-512 (16 lanes): the build targets plain x86-64, where it runs
// 4 wide, and the bf16 kernels convert every layer's weights on each forward and every input
// and delta (bench_update's bf16_convert line times both builds). Every CPU oneDNN runs bf16 on
// has AVX-512BW; elsewhere (and under an AVX2 ISA limit) the generic build runs.
__attribute__((target("avx512f,avx512bw"))) void toBf16Avx512(const float* __restrict src, uint16_t* __restrict dst,
                                                              size_t n) {
  toBf16Loop(src, dst, n);
}

void toBf16Generic(const float* __restrict src, uint16_t* __restrict dst, size_t n) { toBf16Loop(src, dst, n); }

void toBf16(const float* __restrict src, uint16_t* __restrict dst, size_t n) {
  static const bool avx512 = util::useAvx512();  // honours ONEDNN_MAX_CPU_ISA, as oneDNN does
  if (avx512) {
    toBf16Avx512(src, dst, n);
  } else {
    toBf16Generic(src, dst, n);
  }
}

}  // namespace

void roundToBf16(const float* src, uint16_t* dst, size_t n, bool vectorised) {
  if (vectorised) {
    toBf16(src, dst, n);  // the kernels' own conversion
  } else {
    toBf16Generic(src, dst, n);
  }
}

}  // namespace cemsac::nn
