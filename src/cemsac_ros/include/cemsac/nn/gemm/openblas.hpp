// The OpenBLAS backend (cblas through util/blas.hpp): the products of a network layer as the
// networks compute them on OpenBLAS, for float and double. It plans nothing, so it has no
// MlpKernels object: MlpT calls these directly where a workspace has no kernels (OpenBLAS
// configured, double, or a row range another backend did not plan). Each function is the exact
// sequence of cblas calls the networks made before backends existed (the bits of every run).
// Shapes as nn/mlp.hpp: rows are samples, W is out x in row-major.
#pragma once

#include "cemsac/nn/gemm/backend.hpp"

namespace cemsac::nn {
// The registry's record of OpenBLAS (fp32 only; no kernels object, no check beyond
// util::blas::selfCheck(), which gemmSelfCheck runs for every backend).
GemmBackendRecord openBlasBackend();
}  // namespace cemsac::nn

namespace cemsac::nn::openblas {

// y (rows x out, leading dimension out) += x W^T: y holds the bias on entry. x has leading
// dimension ldx. One row (acting) and a width-1 layer (a critic's output) are GEMVs.
template <class S>
void forwardProduct(int rows, int in, int out, const S* x, int ldx, const S* w, S* y);

// gw (out x in) = delta^T X, delta rows x out (contiguous), x leading dimension ldx.
template <class S>
void weightGradient(int rows, int in, int out, const S* delta, const S* x, int ldx, S* gw);

// dx (rows x n, leading dimension lddx) = delta W[:, c0 .. c0 + n): the input gradient of
// columns [c0, c0 + n) (all of them for the layer below: c0 = 0, n = in). out > 1.
template <class S>
void inputGradient(int rows, int in, int out, const S* delta, const S* w, int c0, int n, S* dx, int lddx);

}  // namespace cemsac::nn::openblas
