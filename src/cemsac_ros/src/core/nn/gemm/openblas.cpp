#include "cemsac/nn/gemm/openblas.hpp"

#include "cemsac/util/blas.hpp"

namespace cemsac::nn {
GemmBackendRecord openBlasBackend() {
  GemmBackendRecord b;
  b.name = gemm_backend::kOpenBlas;
  return b;  // fp32, always available, the networks' own calls: nothing else to say
}
}  // namespace cemsac::nn

namespace cemsac::nn::openblas {

using util::blas::Trans;

template <class S>
void forwardProduct(int rows, int in, int out, const S* x, int ldx, const S* w, S* y) {
  if (rows == 1) {
    // acting on one observation: y = W x + b
    util::blas::gemv<S>(Trans::kNo, out, in, S(1), w, in, x, S(1), y);
  } else if (out == 1) {
    // a critic's output layer: y = X w + b
    util::blas::gemv<S>(Trans::kNo, rows, in, S(1), x, ldx, w, S(1), y);
  } else {
    util::blas::gemm<S>(Trans::kNo, Trans::kYes, rows, out, in, S(1), x, ldx, w, in, S(1), y, out);
  }
}

template <class S>
void weightGradient(int rows, int in, int out, const S* delta, const S* x, int ldx, S* gw) {
  if (out == 1) {
    util::blas::gemv<S>(Trans::kYes, rows, in, S(1), x, ldx, delta, S(0), gw);
  } else {
    util::blas::gemm<S>(Trans::kYes, Trans::kNo, out, in, rows, S(1), delta, out, x, ldx, S(0), gw, in);
  }
}

template <class S>
void inputGradient(int rows, int in, int out, const S* delta, const S* w, int c0, int n, S* dx, int lddx) {
  util::blas::gemm<S>(Trans::kNo, Trans::kNo, rows, n, out, S(1), delta, out, w + c0, in, S(0), dx, lddx);
}

template void forwardProduct<float>(int, int, int, const float*, int, const float*, float*);
template void forwardProduct<double>(int, int, int, const double*, int, const double*, double*);
template void weightGradient<float>(int, int, int, const float*, const float*, int, float*);
template void weightGradient<double>(int, int, int, const double*, const double*, int, double*);
template void inputGradient<float>(int, int, int, const float*, const float*, int, int, float*, int);
template void inputGradient<double>(int, int, int, const double*, const double*, int, int, double*, int);

}  // namespace cemsac::nn::openblas
