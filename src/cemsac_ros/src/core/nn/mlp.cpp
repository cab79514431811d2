#include "cemsac/nn/mlp.hpp"

#include <cmath>
#include <stdexcept>
#include <type_traits>

#include "cemsac/nn/gemm/openblas.hpp"
#include "cemsac/util/binary_io.hpp"
#include "cemsac/util/eigen_maps.hpp"

namespace cemsac::nn {

const char* toString(Init init) {
  switch (init) {
    case Init::kTorchDefault:
      return "torch_default";
  }
  return "?";
}

const char* toString(Activation a) {
  switch (a) {
    case Activation::kRelu:
      return "relu";
    case Activation::kTanh:
      return "tanh";
    case Activation::kLeakyRelu:
      return "leaky_relu";
  }
  return "?";
}

namespace {

// The hidden activation in place over the values y; one switch per layer, none per element. ReLU
// and leaky ReLU are NaN-preserving on purpose (select(v < 0, ., v) keeps a NaN), so a diverging
// network shows NaNs at its output instead of having them masked.
template <class S>
void activate(Activation act, util::maps::Vec<S> y) {
  switch (act) {
    case Activation::kRelu:
      y = (y < S(0)).select(S(0), y);
      break;
    case Activation::kTanh:
      y = y.unaryExpr(util::maps::StdTanh());
      break;
    case Activation::kLeakyRelu:
      y = (y < S(0)).select(static_cast<S>(kLeakyReluSlope) * y, y);
      break;
  }
}

// dL/dz from dL/da and the post-activation a, as array expressions, one type per activation so
// that the loops below are compiled once per activation, without a branch on it inside.
struct ReluGrad {
  template <class A, class D>
  static auto apply(const A& a, const D& d) {  // 0 at the kink, as PyTorch
    using S = typename D::Scalar;
    return (a > S(0)).select(d, S(0));
  }
};
struct TanhGrad {
  template <class A, class D>
  static auto apply(const A& a, const D& d) {
    using S = typename D::Scalar;
    return d * (S(1) - a.square());
  }
};
struct LeakyReluGrad {
  template <class A, class D>
  static auto apply(const A& a, const D& d) {  // the slope at 0, as PyTorch
    using S = typename D::Scalar;
    return (a > S(0)).select(d, static_cast<S>(kLeakyReluSlope) * d);
  }
};

// gb = the column sums of d (rows x n), added row by row in row order: the summation order of
// the loop this replaced (Eigen's colwise().sum() adds in a tree, which would change the bits).
template <class S>
void colSum(const S* d, int rows, int n, S* gb) {
  const util::maps::ConstRows<S> D = util::maps::rows(d, rows, n, n);
  util::maps::RowVec<S> g = util::maps::rowVec(gb, n);
  g.setZero();
  for (int r = 0; r < rows; ++r) g += D.row(r);
}

// d = G::apply(a, d) (the activation's derivative), fused with the bias gradient of the layer
// below (its column sums, row by row as colSum) when gb is given.
template <class G, class S>
void gradMaskT(S* d, const S* a, int rows, int n, S* gb) {
  if (!gb) {
    util::maps::Vec<S> dv = util::maps::vec(d, static_cast<Eigen::Index>(rows) * n);
    dv = G::apply(util::maps::vec(a, dv.size()), dv);
    return;
  }
  util::maps::Rows<S> D = util::maps::rows(d, rows, n, n);
  const util::maps::ConstRows<S> A = util::maps::rows(a, rows, n, n);
  util::maps::RowVec<S> g = util::maps::rowVec(gb, n);
  g.setZero();
  for (int r = 0; r < rows; ++r) {
    auto dr = D.row(r);
    dr = G::apply(A.row(r), dr);
    g += dr;
  }
}

// next = G::apply(a, delta w^T), the backward of a width-1 layer (an outer product, no GEMM),
// fused with the bias gradient of the layer below when gb is given.
template <class G, class S>
void outerMaskT(const S* delta, const S* w, const S* a, int rows, int n, S* next, S* gb) {
  const util::maps::ConstRowVec<S> wr = util::maps::rowVec(w, n);
  const util::maps::ConstRows<S> A = util::maps::rows(a, rows, n, n);
  util::maps::Rows<S> N = util::maps::rows(next, rows, n, n);
  if (gb) util::maps::rowVec(gb, n).setZero();
  for (int r = 0; r < rows; ++r) {
    auto nr = N.row(r);
    // the product first, then the mask over it: as one expression g++ compiles the select over
    // a product into a branch per element (not vectorised, mispredicted on ReLU's random signs)
    nr = delta[r] * wr;
    nr = G::apply(A.row(r), nr);
    if (gb) util::maps::rowVec(gb, n) += nr;
  }
}

// The two above with the activation chosen once per call.
template <class S>
void gradMask(Activation act, S* d, const S* a, int rows, int n, S* gb) {
  switch (act) {
    case Activation::kRelu:
      gradMaskT<ReluGrad>(d, a, rows, n, gb);
      break;
    case Activation::kTanh:
      gradMaskT<TanhGrad>(d, a, rows, n, gb);
      break;
    case Activation::kLeakyRelu:
      gradMaskT<LeakyReluGrad>(d, a, rows, n, gb);
      break;
  }
}

template <class S>
void outerMask(Activation act, const S* delta, const S* w, const S* a, int rows, int n, S* next, S* gb) {
  switch (act) {
    case Activation::kRelu:
      outerMaskT<ReluGrad>(delta, w, a, rows, n, next, gb);
      break;
    case Activation::kTanh:
      outerMaskT<TanhGrad>(delta, w, a, rows, n, next, gb);
      break;
    case Activation::kLeakyRelu:
      outerMaskT<LeakyReluGrad>(delta, w, a, rows, n, next, gb);
      break;
  }
}

}  // namespace

template <class S>
MlpT<S>::MlpT(int in, const std::vector<int>& hidden, int out, Activation activation)
    : hidden_(hidden), activation_(activation) {
  if (in <= 0) throw std::invalid_argument("Mlp: input size = " + std::to_string(in) + " must be > 0");
  if (out <= 0) throw std::invalid_argument("Mlp: output size = " + std::to_string(out) + " must be > 0");
  sizes_.push_back(in);
  for (size_t i = 0; i < hidden.size(); ++i) {
    if (hidden[i] <= 0) {
      throw std::invalid_argument("Mlp: hidden[" + std::to_string(i) + "] = " + std::to_string(hidden[i]) +
                                  " must be > 0");
    }
    sizes_.push_back(hidden[i]);
    if (hidden[i] > max_hidden_) max_hidden_ = hidden[i];
  }
  sizes_.push_back(out);
  size_t off = 0;
  for (int l = 0; l < numLayers(); ++l) {
    w_offset_.push_back(off);
    off += static_cast<size_t>(sizes_[l]) * sizes_[l + 1] + sizes_[l + 1];
  }
  param_count_ = off;
}

template <class S>
void MlpT<S>::initialize(S* params, Init init, Rng& rng) const {
  for (int l = 0; l < numLayers(); ++l) {
    const int in = layerIn(l), out = layerOut(l);
    double bound = 0;
    switch (init) {
      case Init::kTorchDefault:
        bound = 1.0 / std::sqrt(static_cast<double>(in));
        break;
    }
    S* w = params + weightOffset(l);
    for (size_t i = 0; i < static_cast<size_t>(in) * out; ++i) w[i] = static_cast<S>(rng.uniform(-bound, bound));
    S* b = params + biasOffset(l);
    for (int j = 0; j < out; ++j) b[j] = static_cast<S>(rng.uniform(-bound, bound));
  }
}

template <class S>
void MlpT<S>::saveParameters(std::ostream& os, const S* params) const {
  util::io::writeHeader(os, "CSMLP", 1);
  util::io::writePod<uint32_t>(os, sizeof(S));
  util::io::writeVector(os, sizes_);
  util::io::writeArray(os, params, param_count_);
  util::io::checkStream(os, "Mlp: save");
}

template <class S>
void MlpT<S>::loadParameters(std::istream& is, S* params) const {
  util::io::readHeader(is, "CSMLP", 1, "Mlp");
  util::io::readExpect<uint32_t>(is, sizeof(S), "Mlp: scalar size in bytes");
  const auto sizes = util::io::readVector<int>(is, 1024, "Mlp: layer sizes");
  if (sizes != sizes_) {
    std::string a, b;
    for (int v : sizes) a += std::to_string(v) + " ";
    for (int v : sizes_) b += std::to_string(v) + " ";
    throw std::runtime_error("Mlp: checkpoint layer sizes [ " + a + "] differ from this network's [ " + b + "]");
  }
  util::io::readArray(is, params, param_count_, "Mlp: parameters");
}

template <class S>
void MlpT<S>::forward(const S* params, const S* x, int ldx, int r0, int r1, MlpWorkspace<S>& ws,
                      const uint16_t* rounded) const {
  (void)rounded;  // double: never rounded
  const int rows = r1 - r0;
  if (rows <= 0) return;
  const int L = numLayers();
  // oneDNN: the planned primitives of this row range (-1: this call runs on OpenBLAS)
  const int e = ws.kernels_ && rows > 1 ? ws.kernels_->entry(r0, r1, ldx) : -1;
  for (int l = 0; l < L; ++l) {
    const int in = layerIn(l), out = layerOut(l);
    const S* xin = l == 0 ? x + static_cast<size_t>(r0) * ldx : ws.act_[l - 1].data() + static_cast<size_t>(r0) * in;
    const int ldin = l == 0 ? ldx : in;
    S* y = ws.act_[l].data() + static_cast<size_t>(r0) * out;
    const S* w = params + weightOffset(l);
    const S* b = params + biasOffset(l);
    if constexpr (std::is_same_v<S, float>) {
      if (e >= 0 && out > 1) {
        // bias and activation fused into the matmul
        ws.kernels_->forwardLayer(e, l, xin, w, b, y, rounded ? rounded + weightOffset(l) : nullptr);
        continue;
      }
    }
    // y starts as the bias in every row and the product is added (beta = 1): this saves BLAS's
    // zeroing pass for beta = 0 and a separate bias pass
    util::maps::rows(y, rows, out, out).rowwise() = util::maps::rowVec(b, out);
    openblas::forwardProduct<S>(rows, in, out, xin, ldin, w, y);
    if (l + 1 < L) activate(activation_, util::maps::vec(y, static_cast<Eigen::Index>(rows) * out));
  }
}

template <class S>
void MlpT<S>::backward(const S* params, const S* x, int ldx, int r0, int r1, MlpWorkspace<S>& ws, S* grad, S* dx,
                       int lddx, int xc0, int nxc) const {
  const int rows = r1 - r0;
  if (rows <= 0) return;
  const int L = numLayers();
  // delta = dL/d(pre-activation) of layer l, rows x out_l
  const S* delta = ws.out_grad_.data() + static_cast<size_t>(r0) * outputSize();
  if (grad) colSum(delta, rows, outputSize(), grad + biasOffset(L - 1));
  const int e = ws.kernels_ && rows > 1 ? ws.kernels_->entry(r0, r1, ldx) : -1;
  for (int l = L - 1; l >= 0; --l) {
    const int in = layerIn(l), out = layerOut(l);
    const S* xin = l == 0 ? x + static_cast<size_t>(r0) * ldx : ws.act_[l - 1].data() + static_cast<size_t>(r0) * in;
    const int ldin = l == 0 ? ldx : in;
    const S* w = params + weightOffset(l);
    if constexpr (std::is_same_v<S, float>) {
      if (e >= 0 && out > 1) {
        // oneDNN: dW = delta^T X and delta W in one call (bf16 converts delta once for both)
        S* gw = grad ? grad + weightOffset(l) : nullptr;
        if (l > 0) {
          std::vector<S>& buf = ((L - 1 - l) % 2 == 0) ? ws.delta_a_ : ws.delta_b_;
          S* next = buf.data() + static_cast<size_t>(r0) * in;
          ws.kernels_->backwardLayer(e, l, delta, xin, w, gw, next);
          gradMask(activation_, next, ws.act_[l - 1].data() + static_cast<size_t>(r0) * in, rows, in,
                   grad ? grad + biasOffset(l - 1) : nullptr);
          delta = next;
        } else if (dx && nxc > 0 && xc0 == ws.dx_first_ && nxc == ws.dx_count_) {
          // the declared columns alone (rows x nxc, then into dx's leading dimension)
          S* cols = ws.dx_full_.data() + static_cast<size_t>(r0) * nxc;
          ws.kernels_->backwardInputColumns(e, delta, xin, w, gw, cols);
          util::maps::rows(dx + static_cast<size_t>(r0) * lddx, rows, nxc, lddx) =
              util::maps::rows(static_cast<const S*>(cols), rows, nxc, nxc);
        } else {
          const bool want_dx = dx && nxc > 0;
          S* full = want_dx ? ws.dx_full_.data() + static_cast<size_t>(r0) * in : nullptr;
          ws.kernels_->backwardLayer(e, l, delta, xin, w, gw, full);
          if (want_dx) {
            util::maps::rows(dx + static_cast<size_t>(r0) * lddx, rows, nxc, lddx) =
                util::maps::rows(static_cast<const S*>(full), rows, in, in).middleCols(xc0, nxc);
          }
        }
        continue;
      }
    }
    // weight gradient: dW = delta^T X (the bias gradient was summed when delta was formed)
    if (grad) openblas::weightGradient<S>(rows, in, out, delta, xin, ldin, grad + weightOffset(l));
    if (l > 0) {
      // delta of the layer below: (delta W) times its activation's derivative
      std::vector<S>& buf = ((L - 1 - l) % 2 == 0) ? ws.delta_a_ : ws.delta_b_;
      S* next = buf.data() + static_cast<size_t>(r0) * in;
      const S* a = ws.act_[l - 1].data() + static_cast<size_t>(r0) * in;
      S* gb = grad ? grad + biasOffset(l - 1) : nullptr;
      if (out == 1) {
        // outer product delta w^T fused with the derivative: no GEMM for a width-1 layer
        outerMask(activation_, delta, w, a, rows, in, next, gb);
      } else {
        openblas::inputGradient<S>(rows, in, out, delta, w, 0, in, next, in);
        gradMask(activation_, next, a, rows, in, gb);
      }
      delta = next;
    } else if (dx && nxc > 0) {
      // input gradient for the requested columns only: dx = delta W[:, xc0 .. xc0+nxc)
      S* d = dx + static_cast<size_t>(r0) * lddx;
      if (out == 1) {
        // the outer product delta w[xc0 .. xc0+nxc)
        util::maps::rows(d, rows, nxc, lddx).matrix().noalias() =
            util::maps::vec(delta, rows).matrix() * util::maps::rowVec(w + xc0, nxc).matrix();
      } else {
        openblas::inputGradient<S>(rows, in, out, delta, w, xc0, nxc, d, lddx);
      }
    }
  }
}

template <class S>
MlpWorkspace<S>::MlpWorkspace(const MlpWorkspace& o)
    : max_rows_(o.max_rows_),
      act_(o.act_),
      out_grad_(o.out_grad_),
      delta_a_(o.delta_a_),
      delta_b_(o.delta_b_),
      kernels_(o.kernels_ ? o.kernels_->clone() : nullptr),
      dx_full_(o.dx_full_),
      dx_first_(o.dx_first_),
      dx_count_(o.dx_count_) {}

template <class S>
MlpWorkspace<S>& MlpWorkspace<S>::operator=(const MlpWorkspace& o) {
  if (this != &o) *this = MlpWorkspace(o);
  return *this;
}

template <class S>
MlpWorkspace<S>::MlpWorkspace(const MlpT<S>& net, int max_rows, const GemmConfig& gemm)
    : MlpWorkspace(net, max_rows, gemm, 0, 0) {}

template <class S>
MlpWorkspace<S>::MlpWorkspace(const MlpT<S>& net, int max_rows, const GemmConfig& gemm, int dx_first, int dx_count)
    : max_rows_(max_rows), dx_first_(dx_first), dx_count_(dx_count) {
  if (max_rows <= 0) {
    throw std::invalid_argument("MlpWorkspace: max_rows = " + std::to_string(max_rows) + " must be > 0");
  }
  if (dx_first < 0 || dx_count < 0 || dx_first + dx_count > net.inputSize()) {
    throw std::invalid_argument("MlpWorkspace: input-gradient columns [" + std::to_string(dx_first) + ", " +
                                std::to_string(dx_first + dx_count) + ") are not inside the network's " +
                                std::to_string(net.inputSize()) + " inputs");
  }
  for (int l = 0; l < net.numLayers(); ++l) {
    act_.emplace_back(static_cast<size_t>(max_rows) * net.layerOut(l), S(0));
  }
  out_grad_.assign(static_cast<size_t>(max_rows) * net.outputSize(), S(0));
  const size_t hid = static_cast<size_t>(max_rows) * net.maxHiddenWidth();
  delta_a_.assign(hid, S(0));
  delta_b_.assign(hid, S(0));
  (void)gemm;  // double: always OpenBLAS
  if constexpr (std::is_same_v<S, float>) {
    const GemmConfig r = resolve(gemm);
    MlpShape shape;
    shape.sizes.push_back(net.inputSize());
    for (int l = 0; l < net.numLayers(); ++l) shape.sizes.push_back(net.layerOut(l));
    shape.activation = static_cast<int>(net.activation());
    shape.dx_first = dx_first;
    shape.dx_count = dx_count;
    kernels_ = makeMlpKernels(shape, max_rows, r);  // nullptr: OpenBLAS, the networks' own calls
    if (kernels_) dx_full_.assign(static_cast<size_t>(max_rows) * net.inputSize(), S(0));
  }
}

template class MlpT<float>;
template class MlpT<double>;
template class MlpWorkspace<float>;
template class MlpWorkspace<double>;

}  // namespace cemsac::nn
