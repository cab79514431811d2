// Eigen views of the core's flat buffers, and the elementwise functions applied through them.
//
// The buffers stay what they are (the flat parameter vector, the workspaces' std::vectors, the
// replay buffer's arrays): row-major, one sample per row, a row at data + r * ld. These maps give
// them Eigen's expression language without copying or allocating. They are Unaligned on
// purpose: a row range r0 > 0 of a workspace, a layer's bias inside the flat parameter vector and
// a batch column block start at any float.
//
// Transcendentals and sqrt go through the C library (std::tanh, std::exp, std::log, std::sqrt)
// via unaryExpr, not through Eigen's vectorised .tanh()/.exp()/.log()/.sqrt(): under Eigen's
// default EIGEN_FAST_MATH, float sqrt is an rsqrt estimate plus one Newton step and float tanh a
// rational approximation, neither bit-equal to libm. The core keeps libm's results, so that a
// run is the same bits it was before the core used Eigen and the double gradient checks keep
// libm's accuracy.
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace cemsac::util::maps {

template <class S>
using RowArray = Eigen::Array<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// rows x cols, row-major, row r at data + r * ld (ld >= cols)
template <class S>
using Rows = Eigen::Map<RowArray<S>, Eigen::Unaligned, Eigen::OuterStride<>>;
template <class S>
using ConstRows = Eigen::Map<const RowArray<S>, Eigen::Unaligned, Eigen::OuterStride<>>;
// n contiguous values as a column (one value per sample, or a whole buffer taken linearly)
template <class S>
using Vec = Eigen::Map<Eigen::Array<S, Eigen::Dynamic, 1>>;
template <class S>
using ConstVec = Eigen::Map<const Eigen::Array<S, Eigen::Dynamic, 1>>;
// n contiguous values as a row (a bias, one sample's features), for row-wise broadcasting
template <class S>
using RowVec = Eigen::Map<Eigen::Array<S, 1, Eigen::Dynamic>>;
template <class S>
using ConstRowVec = Eigen::Map<const Eigen::Array<S, 1, Eigen::Dynamic>>;

template <class S>
Rows<S> rows(S* data, Eigen::Index rows, Eigen::Index cols, Eigen::Index ld) {
  return Rows<S>(data, rows, cols, Eigen::OuterStride<>(ld));
}
template <class S>
ConstRows<S> rows(const S* data, Eigen::Index rows, Eigen::Index cols, Eigen::Index ld) {
  return ConstRows<S>(data, rows, cols, Eigen::OuterStride<>(ld));
}
template <class S>
Vec<S> vec(S* data, Eigen::Index n) {
  return Vec<S>(data, n);
}
template <class S>
ConstVec<S> vec(const S* data, Eigen::Index n) {
  return ConstVec<S>(data, n);
}
template <class S>
RowVec<S> rowVec(S* data, Eigen::Index n) {
  return RowVec<S>(data, n);
}
template <class S>
ConstRowVec<S> rowVec(const S* data, Eigen::Index n) {
  return ConstRowVec<S>(data, n);
}

// The C library's functions as Eigen functors: x.unaryExpr(util::maps::StdTanh()).
struct StdTanh {
  template <class S>
  S operator()(S v) const {
    return std::tanh(v);
  }
};
struct StdExp {
  template <class S>
  S operator()(S v) const {
    return std::exp(v);
  }
};
struct StdLog {
  template <class S>
  S operator()(S v) const {
    return std::log(v);
  }
};
struct StdSqrt {
  template <class S>
  S operator()(S v) const {
    return std::sqrt(v);
  }
};

}  // namespace cemsac::util::maps
