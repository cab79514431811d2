// Dense multi-layer perceptron: hidden layers with one activation (ReLU by default; tanh or
// leaky ReLU for the CEM-RL networks), linear output, one flat parameter buffer.
//
// Split as MuJoCo splits mjModel/mjData: MlpT is the const architecture (sizes and where each
// layer's parameters lie in the flat buffer); parameters are a caller-owned S array of
// paramCount(); MlpWorkspace holds the activations for up to max_rows samples, allocated once,
// so forward/backward never allocate. A network is read and written as one flat vector (the
// CEM genome) without copying layer by layer.
//
// Flat layout, PyTorch's nn.Sequential state_dict order: for each layer l,
//   W_l (out_l x in_l, row-major, i.e. torch's Linear.weight) then b_l (out_l).
// Shapes: batches are row-major, one sample per row (rows x features, leading dimension given).
//
// Row ranges: forward/backward work on rows [r0, r1) of a batch and touch only those rows of
// the workspace, so that threads can split a batch over one shared workspace. Parameter
// gradients are written (not accumulated) for the rows given: threads write to separate
// gradient buffers and the optimiser sums them.
//
// GEMM backend (nn/gemm/backend.hpp): a float workspace runs on the backend it is built with
// (an argument; OpenBLAS fp32 when none is given) and, for oneDNN, owns the primitives of its
// network's layers for its planned row ranges. double always runs on OpenBLAS.
#pragma once

#include <cstddef>
#include <cstdint>
#include <istream>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include <cemsac_common/rng.hpp>

#include "cemsac/nn/gemm/backend.hpp"

namespace cemsac::nn {

// Initialisation schemes (the RNG draws W_l row-major then b_l, layer by layer):
//   kTorchDefault  PyTorch's nn.Linear default (kaiming_uniform(a=sqrt(5))): W and b ~
//                  U(-1/sqrt(in), 1/sqrt(in)). The reference code (Tianshou, CEM-RL) uses it.
// The only one: no configuration chooses another (Xavier and He were here, unreachable).
enum class Init { kTorchDefault };
const char* toString(Init init);

// Hidden-layer activations (the output layer is always linear):
//   kRelu       max(z, 0) (SAC's and CEM-SAC's networks, Tianshou).
//   kTanh       tanh(z) (CEM-RL's actors).
//   kLeakyRelu  z > 0 ? z : kLeakyReluSlope * z (CEM-RL's critics, F.leaky_relu's default slope).
// Backward takes the derivative from the post-activation value a (ReLU and leaky ReLU: a > 0
// iff z > 0, 0 or the slope at the kink as in PyTorch; tanh: 1 - a^2).
enum class Activation { kRelu, kTanh, kLeakyRelu };
inline constexpr double kLeakyReluSlope = 0.01;
const char* toString(Activation a);

template <class S>
class MlpWorkspace;

template <class S>
class MlpT {
 public:
  // in > 0, out > 0, every hidden size > 0 (throws std::invalid_argument naming the bad size).
  MlpT(int in, const std::vector<int>& hidden, int out, Activation activation = Activation::kRelu);

  int inputSize() const { return sizes_.front(); }
  int outputSize() const { return sizes_.back(); }
  const std::vector<int>& hiddenSizes() const { return hidden_; }
  int numLayers() const { return static_cast<int>(sizes_.size()) - 1; }  // linear layers
  int layerIn(int l) const { return sizes_[l]; }
  int layerOut(int l) const { return sizes_[l + 1]; }
  size_t weightOffset(int l) const { return w_offset_[l]; }
  size_t biasOffset(int l) const { return w_offset_[l] + static_cast<size_t>(sizes_[l]) * sizes_[l + 1]; }
  size_t paramCount() const { return param_count_; }
  int maxHiddenWidth() const { return max_hidden_; }
  Activation activation() const { return activation_; }

  void initialize(S* params, Init init, Rng& rng) const;

  // Checkpoint of a parameter buffer of this architecture (a genome, an elite, a mean actor):
  // header, layer sizes, scalar size, then the paramCount() values. loadParameters() requires
  // the same layer sizes and scalar type (std::runtime_error otherwise).
  void saveParameters(std::ostream& os, const S* params) const;
  void loadParameters(std::istream& is, S* params) const;

  // Forward rows [r0, r1) of x (leading dimension ldx >= inputSize()). The output lands in
  // ws.output() rows [r0, r1) (leading dimension outputSize()). rounded (float, a bf16
  // workspace; ignored otherwise): the parameters already rounded to bf16 by their owner
  // (paramCount() values, params' layout; nn::toBf16Bits of each), so that the layers do not
  // round the weights again; it must stay unchanged until the backward of this forward has run.
  void forward(const S* params, const S* x, int ldx, int r0, int r1, MlpWorkspace<S>& ws,
               const uint16_t* rounded = nullptr) const;

  // Backward for rows [r0, r1) after forward() of the same rows; ws.outputGrad() rows [r0, r1)
  // must hold dL/dy. Writes dL/dparams into grad (paramCount(), overwritten; nullptr: skip)
  // and dL/dx[:, xc0 .. xc0+nxc) into dx (rows at dx + r*lddx; nullptr: skip), so that a
  // critic can return the gradient for its action columns only.
  void backward(const S* params, const S* x, int ldx, int r0, int r1, MlpWorkspace<S>& ws, S* grad, S* dx, int lddx,
                int xc0, int nxc) const;

 private:
  std::vector<int> sizes_;
  std::vector<int> hidden_;
  std::vector<size_t> w_offset_;
  size_t param_count_ = 0;
  int max_hidden_ = 0;
  Activation activation_ = Activation::kRelu;
};

template <class S>
class MlpWorkspace {
 public:
  // The given backend (resolved here; float only, double always runs on OpenBLAS). The default
  // is OpenBLAS fp32, the behaviour before backends existed. The backend is the workspace's
  // own: two workspaces of one network in one process may run on different backends.
  explicit MlpWorkspace(const MlpT<S>& net, int max_rows, const GemmConfig& gemm = GemmConfig{});
  // The same, for an owner whose backward() calls ask for the input gradient of columns
  // [dx_first, dx_first + dx_count) (a critic: its action columns): oneDNN then computes those
  // columns of the first layer's delta W alone, not all of them. Other column ranges still work
  // (the whole product, then the copy). Throws std::invalid_argument when the range is not
  // inside [0, inputSize()).
  MlpWorkspace(const MlpT<S>& net, int max_rows, const GemmConfig& gemm, int dx_first, int dx_count);
  // Copies get their own primitives and buffers (nothing mutable is shared).
  MlpWorkspace(const MlpWorkspace& o);
  MlpWorkspace& operator=(const MlpWorkspace& o);
  MlpWorkspace(MlpWorkspace&&) noexcept = default;
  MlpWorkspace& operator=(MlpWorkspace&&) noexcept = default;
  ~MlpWorkspace() = default;
  int maxRows() const { return max_rows_; }
  // The oneDNN kernels, or nullptr when the networks' OpenBLAS code runs.
  const MlpKernels* kernels() const { return kernels_.get(); }
  // True when the layers run bf16 matmuls (the owner of the parameters may then keep their
  // rounding and pass it to forward()).
  bool bf16() const { return kernels_ && kernels_->bf16(); }
  S* output() { return act_.back().data(); }
  const S* output() const { return act_.back().data(); }
  S* outputGrad() { return out_grad_.data(); }
  // Post-activation output of layer l (rows x layerOut(l)); the last layer is the output.
  const S* activation(int l) const { return act_[l].data(); }

 private:
  template <class>
  friend class MlpT;
  int max_rows_;
  std::vector<std::vector<S>> act_;
  std::vector<S> out_grad_;
  std::vector<S> delta_a_, delta_b_;
  std::unique_ptr<MlpKernels> kernels_;
  std::vector<S> dx_full_;           // oneDNN: the full input gradient of layer 0 (its columns are then copied)
  int dx_first_ = 0, dx_count_ = 0;  // the declared input-gradient columns (0 columns: none)
};

using Mlp = MlpT<float>;

}  // namespace cemsac::nn
