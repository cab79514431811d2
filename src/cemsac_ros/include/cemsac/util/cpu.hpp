// What this CPU offers the learning core, read once: the one place every dispatch decision and
// every benchmark label asks (the AVX-512 builds of Adam's pass and of the bf16 rounding, bf16's
// availability, gemm_backend: auto, the `cpu_family=... avx512f=... avx512_bf16=...` labels).
//
// The CPU's own flags come from cpuid (__builtin_cpu_supports), the family and model from
// /proc/cpuinfo. Family 25 came both with AVX-512 (Zen 4) and without it (a VM exposing only
// AVX2 and FMA), so a figure is named by its flags, never by its family alone.
//
// oneDNN's ISA limit (ONEDNN_MAX_CPU_ISA, else DNNL_MAX_CPU_ISA, e.g. `=AVX2`) is honoured by
// everything here as oneDNN honours it: the effective ISA is oneDNN's own answer
// (dnnl_get_effective_cpu_isa), and the project's own AVX-512 loops run only where that ISA is
// an AVX-512 one. So `ONEDNN_MAX_CPU_ISA=AVX2` on an AVX-512 machine runs the whole AVX2 path
// (CI does, for the affected tests), and a figure measured under a limit says so in its label.
#pragma once

#include <string>

namespace cemsac::util {

struct CpuFeatures {
  int family = -1;    // /proc/cpuinfo "cpu family" (25 AMD Zen 3/4, 26 Zen 5, 6 most Intel); -1 unknown
  std::string model;  // /proc/cpuinfo "model name"
  // the CPU's own flags
  bool avx2 = false, fma = false;
  bool avx512f = false, avx512bw = false, avx512_bf16 = false;
  // the limit set in the environment, as oneDNN reads it: the variable's name and value ("" none)
  std::string isa_limit_var, isa_limit;
  // oneDNN's effective ISA under that limit, in oneDNN's words ("avx2", "avx512_core_bf16", ...)
  std::string onednn_isa;
  bool onednn_avx512 = false;       // that ISA is avx512_core or better
  bool onednn_avx512_bf16 = false;  // that ISA is avx512_core_bf16 or better
};

// Read once per process (thread-safe).
const CpuFeatures& cpu();

// The project's own AVX-512 loops (AVX-512F and BW) may run: the CPU has them and oneDNN's
// effective ISA (so any limit) is an AVX-512 one.
bool useAvx512();

// "cpu_family=25 avx512f=0 avx512_bf16=0 onednn_isa=avx2", plus " isa_limit=ONEDNN_MAX_CPU_ISA=AVX2"
// when one is set: the words every benchmark line and run record names its CPU with.
std::string cpuLabel();

// The same for people: "AMD EPYC (cpu family 25; AVX2, FMA, no AVX-512; oneDNN ISA avx2)".
std::string cpuDescription();

}  // namespace cemsac::util
