// Small helpers shared by the core's sources (private: not installed, not part of the API).
#pragma once

#include <cstddef>
#include <cstring>
#include <sstream>
#include <string>

namespace cemsac::detail {

// A number as validate() messages print it ("0.005", "1e-06").
inline std::string numberText(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Copies rows [r0, r1) of `cols` values from src (leading dimension ld_src) to dst (ld_dst).
template <class S>
void copyRows(const S* src, int ld_src, S* dst, int ld_dst, int cols, int r0, int r1) {
  for (int r = r0; r < r1; ++r) {
    std::memcpy(dst + static_cast<size_t>(r) * ld_dst, src + static_cast<size_t>(r) * ld_src, sizeof(S) * cols);
  }
}

}  // namespace cemsac::detail
