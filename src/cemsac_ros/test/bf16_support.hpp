// bf16 tests on a machine that cannot run bf16 (no AVX-512, or ONEDNN_MAX_CPU_ISA=AVX2): they
// skip with the reason printed. Where the CPU has AVX512_BF16 and oneDNN's ISA includes it, a
// refusal is a defect, and the test fails instead of skipping.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "cemsac/nn/gemm/backend.hpp"
#include "cemsac/nn/gemm/onednn.hpp"
#include "cemsac/util/cpu.hpp"

// Use as the first statement of a test body (GTEST_SKIP and FAIL return from it).
#define CEMSAC_SKIP_WITHOUT_BF16()                                                                                \
  do {                                                                                                            \
    const std::string& why_bf16_ = ::cemsac::nn::bf16Unavailable();                                               \
    if (!why_bf16_.empty()) {                                                                                     \
      const ::cemsac::util::CpuFeatures& cpu_ = ::cemsac::util::cpu();                                            \
      if (cpu_.avx512_bf16 && cpu_.onednn_avx512_bf16) {                                                          \
        FAIL() << "bf16 refused on a CPU with AVX512_BF16 (" << ::cemsac::util::cpuLabel() << "): " << why_bf16_; \
      }                                                                                                           \
      GTEST_SKIP() << why_bf16_;                                                                                  \
    }                                                                                                             \
  } while (0)
