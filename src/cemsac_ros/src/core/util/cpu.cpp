#include "cemsac/util/cpu.hpp"

#include <oneapi/dnnl/dnnl.h>

#include <cstdlib>
#include <fstream>

namespace cemsac::util {
namespace {

std::string cpuinfoField(const std::string& text, const char* name) {
  size_t at = 0;
  const std::string key(name);
  while ((at = text.find(key, at)) != std::string::npos) {
    if (at == 0 || text[at - 1] == '\n') {
      const size_t colon = text.find(':', at), eol = text.find('\n', at);
      if (colon != std::string::npos && colon < eol) {
        const size_t from = text.find_first_not_of(" \t", colon + 1);
        return from < eol ? text.substr(from, eol - from) : "";
      }
    }
    at += key.size();
  }
  return "";
}

const char* isaName(dnnl_cpu_isa_t isa) {
  switch (isa) {
    case dnnl_cpu_isa_sse41:
      return "sse41";
    case dnnl_cpu_isa_avx:
      return "avx";
    case dnnl_cpu_isa_avx2:
      return "avx2";
    case dnnl_cpu_isa_avx512_mic:
      return "avx512_mic";
    case dnnl_cpu_isa_avx512_mic_4ops:
      return "avx512_mic_4ops";
    case dnnl_cpu_isa_avx512_core:
      return "avx512_core";
    case dnnl_cpu_isa_avx512_core_vnni:
      return "avx512_core_vnni";
    case dnnl_cpu_isa_avx512_core_bf16:
      return "avx512_core_bf16";
    case dnnl_cpu_isa_avx512_core_amx:
      return "avx512_core_amx";
    case dnnl_cpu_isa_avx2_vnni:
      return "avx2_vnni";
    default:
      return "other";
  }
}

// oneDNN's ISA values are bit masks of the features they include: avx512_core's bits are a
// subset of every ISA that contains it (avx2_vnni's are not, though its value is larger).
bool includes(dnnl_cpu_isa_t isa, dnnl_cpu_isa_t part) {
  const unsigned a = static_cast<unsigned>(isa), p = static_cast<unsigned>(part);
  return (a & p) == p;
}

CpuFeatures read() {
  CpuFeatures f;
  std::ifstream in("/proc/cpuinfo");
  std::string text, line;
  // the first processor's block is enough (all cores of these machines are alike)
  while (std::getline(in, line) && !line.empty()) text += line + "\n";
  try {
    const std::string fam = cpuinfoField(text, "cpu family");
    if (!fam.empty()) f.family = std::stoi(fam);
  } catch (const std::exception&) {
    f.family = -1;
  }
  f.model = cpuinfoField(text, "model name");
  __builtin_cpu_init();
  f.avx2 = __builtin_cpu_supports("avx2");
  f.fma = __builtin_cpu_supports("fma");
  f.avx512f = __builtin_cpu_supports("avx512f");
  f.avx512bw = __builtin_cpu_supports("avx512bw");
  f.avx512_bf16 = __builtin_cpu_supports("avx512bf16");
  // oneDNN reads ONEDNN_MAX_CPU_ISA first, then DNNL_MAX_CPU_ISA
  for (const char* var : {"ONEDNN_MAX_CPU_ISA", "DNNL_MAX_CPU_ISA"}) {
    const char* v = std::getenv(var);
    if (v && *v) {
      f.isa_limit_var = var;
      f.isa_limit = v;
      break;
    }
  }
  const dnnl_cpu_isa_t isa = dnnl_get_effective_cpu_isa();
  f.onednn_isa = isaName(isa);
  f.onednn_avx512 = includes(isa, dnnl_cpu_isa_avx512_core);
  f.onednn_avx512_bf16 = includes(isa, dnnl_cpu_isa_avx512_core_bf16);
  return f;
}

}  // namespace

const CpuFeatures& cpu() {
  static const CpuFeatures f = read();
  return f;
}

namespace {
// Read when the library loads: reading /proc/cpuinfo allocates, and the first dispatch decision
// may fall inside an update, which must allocate nothing (test_no_alloc).
[[maybe_unused]] const CpuFeatures& g_read_at_load = cpu();
}  // namespace

bool useAvx512() {
  const CpuFeatures& f = cpu();
  return f.avx512f && f.avx512bw && f.onednn_avx512;
}

std::string cpuLabel() {
  const CpuFeatures& f = cpu();
  std::string s = "cpu_family=" + std::to_string(f.family) + " avx512f=" + (f.avx512f ? "1" : "0") +
                  " avx512_bf16=" + (f.avx512_bf16 ? "1" : "0") + " onednn_isa=" + f.onednn_isa;
  if (!f.isa_limit.empty()) s += " isa_limit=" + f.isa_limit_var + "=" + f.isa_limit;
  return s;
}

std::string cpuDescription() {
  const CpuFeatures& f = cpu();
  std::string s =
      (f.model.empty() ? std::string("unknown CPU") : f.model) + " (cpu family " + std::to_string(f.family) + "; ";
  s += f.avx2 ? "AVX2" : "no AVX2";
  if (f.fma) s += ", FMA";
  if (f.avx512f) {
    s += ", AVX-512F";
    s += f.avx512_bf16 ? ", AVX512_BF16" : ", no AVX512_BF16";
  } else {
    s += ", no AVX-512";
  }
  s += "; oneDNN ISA " + f.onednn_isa;
  if (!f.isa_limit.empty()) s += " under " + f.isa_limit_var + "=" + f.isa_limit;
  return s + ")";
}

}  // namespace cemsac::util
