// Central finite differences in double precision for the backward-pass tests.
//
// For each checked coordinate i: numeric = (f(x + h e_i) - f(x - h e_i)) / (2 h), compared with
// the analytic value by |a - n| <= rel * max(|a|, |n|) + abs_floor (a relative error with an
// absolute floor, as MuJoCo's derivative tests). The result also counts coordinates where the
// two values are bit-identical: a test asserts that not all are, which catches a check that
// compares a quantity with itself.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace cemsac::test {

struct GradCheck {
  size_t checked = 0;
  size_t failures = 0;
  size_t identical = 0;
  double max_abs_diff = 0;
  std::string first_failure;
};

// x: the parameters f reads (perturbed in place and restored); analytic: df/dx at x.
inline GradCheck checkGradient(double* x, const double* analytic, size_t n, const std::function<double()>& f,
                               double h = 1e-6, double rel = 1e-6, double abs_floor = 1e-9) {
  GradCheck r;
  for (size_t i = 0; i < n; ++i) {
    const double x0 = x[i];
    x[i] = x0 + h;
    const double fp = f();
    x[i] = x0 - h;
    const double fm = f();
    x[i] = x0;
    const double num = (fp - fm) / (2 * h);
    const double a = analytic[i];
    const double diff = std::fabs(a - num);
    ++r.checked;
    if (a == num) ++r.identical;
    if (diff > r.max_abs_diff) r.max_abs_diff = diff;
    if (!(diff <= rel * std::max(std::fabs(a), std::fabs(num)) + abs_floor)) {
      if (r.failures == 0) {
        r.first_failure =
            "coordinate " + std::to_string(i) + ": analytic " + std::to_string(a) + ", numeric " + std::to_string(num);
      }
      ++r.failures;
    }
  }
  return r;
}

// The standard assertions on a GradCheck.
inline void expectGradientOk(const GradCheck& r, const std::string& what) {
  EXPECT_GT(r.checked, 0u) << what;
  EXPECT_EQ(r.failures, 0u) << what << ": " << r.failures << " of " << r.checked << " coordinates off; first "
                            << r.first_failure;
  EXPECT_LT(r.identical, r.checked) << what << ": analytic and numeric values are bit-identical everywhere";
  EXPECT_GT(r.max_abs_diff, 0.0) << what;
}

}  // namespace cemsac::test
