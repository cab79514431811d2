// bf16 rounding as the bf16 kernels do it, shared by the oneDNN backend, Adam (which writes the
// bf16 copy of the parameters it steps) and the critics (which keep that copy).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace cemsac::nn {

// fp32 -> bf16 exactly as the bf16 kernels round their inputs: to nearest, ties to even; a NaN
// stays a quiet NaN; denormals are rounded, not flushed. vectorised: the AVX-512 build of the
// loop where the CPU has AVX-512BW (the kernels' choice), else the generic build; both give the
// same bits (integer arithmetic only).
void roundToBf16(const float* src, uint16_t* dst, size_t n, bool vectorised = true);

// The rounding of one value (roundToBf16's loop body), for loops that round as they go (Adam's
// pass writes the bf16 copy of the parameters it steps). Integer arithmetic only: the same bits
// in every build.
[[gnu::always_inline]] inline uint16_t toBf16Bits(float x) {
  uint32_t u;
  std::memcpy(&u, &x, sizeof(u));
  const bool nan = (u & 0x7fffffffu) > 0x7f800000u;
  const uint32_t rounded = (u + 0x7fffu + ((u >> 16) & 1u)) >> 16;
  return static_cast<uint16_t>(nan ? ((u >> 16) | 0x40u) : rounded);
}

}  // namespace cemsac::nn
