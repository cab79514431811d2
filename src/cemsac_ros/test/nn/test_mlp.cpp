// nn/mlp.hpp: layout, initialisation, forward against hand-computed values, every backward
// path against central finite differences in double for each hidden activation (ReLU, tanh,
// leaky ReLU), row-range splitting, overfitting.
#include "cemsac/nn/mlp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <vector>

#include "../gradient_check.hpp"
#include "cemsac/nn/adam.hpp"

namespace cemsac::nn {
namespace {

TEST(Mlp, FlatLayoutIsTorchStateDictOrder) {
  MlpT<float> net(3, {4, 5}, 2);
  EXPECT_EQ(net.numLayers(), 3);
  EXPECT_EQ(net.weightOffset(0), 0u);
  EXPECT_EQ(net.biasOffset(0), 12u);  // W0 is 4 x 3
  EXPECT_EQ(net.weightOffset(1), 16u);
  EXPECT_EQ(net.biasOffset(1), 36u);  // W1 is 5 x 4
  EXPECT_EQ(net.weightOffset(2), 41u);
  EXPECT_EQ(net.biasOffset(2), 51u);  // W2 is 2 x 5
  EXPECT_EQ(net.paramCount(), 53u);
  EXPECT_THROW(MlpT<float>(0, {4}, 1), std::invalid_argument);
  EXPECT_THROW(MlpT<float>(3, {4, -1}, 1), std::invalid_argument);
}

TEST(Mlp, InitialisationBoundsAndDeterminism) {
  MlpT<double> net(16, {64}, 4);
  std::vector<double> p(net.paramCount());
  Rng rng(1);
  net.initialize(p.data(), Init::kTorchDefault, rng);
  const double wb = 1.0 / 4.0;  // 1 / sqrt(in)
  double wmax = 0;
  for (size_t i = 0; i < 16 * 64; ++i) wmax = std::max(wmax, std::fabs(p[i]));
  EXPECT_LE(wmax, wb);
  EXPECT_GT(wmax, 0.9 * wb);  // 1024 uniform draws reach close to the bound
  const double b0 = p[net.biasOffset(0)];
  EXPECT_NE(b0, 0.0);
  EXPECT_LE(std::fabs(b0), 0.25);
  std::vector<double> q(net.paramCount());
  Rng rng2(1);
  net.initialize(q.data(), Init::kTorchDefault, rng2);
  EXPECT_EQ(p, q);
}

TEST(Mlp, ParameterCheckpointRoundTripAndArchitectureCheck) {
  MlpT<float> net(3, {5}, 2), other(3, {6}, 2);
  Rng rng(8);
  std::vector<float> p(net.paramCount()), q(net.paramCount());
  net.initialize(p.data(), Init::kTorchDefault, rng);
  std::stringstream s;
  net.saveParameters(s, p.data());
  net.loadParameters(s, q.data());
  EXPECT_EQ(p, q);
  std::stringstream s2;
  net.saveParameters(s2, p.data());
  std::vector<float> r(other.paramCount());
  try {
    other.loadParameters(s2, r.data());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("layer sizes [ 3 5 2 ] differ from this network's [ 3 6 2 ]"),
              std::string::npos)
        << e.what();
  }
}

// A 2-2-1 network with literal weights: the output worked out by hand.
TEST(Mlp, ForwardHandComputed) {
  MlpT<double> net(2, {2}, 1);
  // W0 = [[1, -1], [0.5, 2]], b0 = [0.1, -3]; W1 = [[2, -1]], b1 = [0.25]
  std::vector<double> p = {1, -1, 0.5, 2, 0.1, -3, 2, -1, 0.25};
  MlpWorkspace<double> ws(net, 2);
  const std::vector<double> x = {3, 1, -1, 2};  // two samples
  net.forward(p.data(), x.data(), 2, 0, 2, ws);
  // sample 0: h = relu([3 - 1 + 0.1, 1.5 + 2 - 3]) = [2.1, 0.5]; y = 4.2 - 0.5 + 0.25 = 3.95
  // sample 1: h = relu([-1 - 2 + 0.1, -0.5 + 4 - 3]) = [0, 0.5]; y = -0.5 + 0.25 = -0.25
  EXPECT_DOUBLE_EQ(ws.output()[0], 3.95);
  EXPECT_DOUBLE_EQ(ws.output()[1], -0.25);
}

// The same network with the other activations. Pre-activations: sample 0 z = [2.1, 0.5],
// sample 1 z = [-2.9, 0.5].
TEST(Mlp, ForwardHandComputedTanhAndLeakyRelu) {
  const std::vector<double> p = {1, -1, 0.5, 2, 0.1, -3, 2, -1, 0.25};
  const std::vector<double> x = {3, 1, -1, 2};
  MlpT<double> tanh_net(2, {2}, 1, Activation::kTanh);
  EXPECT_EQ(tanh_net.activation(), Activation::kTanh);
  MlpWorkspace<double> wt(tanh_net, 2);
  tanh_net.forward(p.data(), x.data(), 2, 0, 2, wt);
  // y = 2 tanh(z_0) - tanh(z_1) + 0.25
  EXPECT_NEAR(wt.output()[0], 2 * std::tanh(2.1) - std::tanh(0.5) + 0.25, 1e-15);
  EXPECT_NEAR(wt.output()[1], 2 * std::tanh(-2.9) - std::tanh(0.5) + 0.25, 1e-15);
  MlpT<double> leaky_net(2, {2}, 1, Activation::kLeakyRelu);
  MlpWorkspace<double> wl(leaky_net, 2);
  leaky_net.forward(p.data(), x.data(), 2, 0, 2, wl);
  // sample 0: both positive, as ReLU: 3.95; sample 1: h = [0.01 * -2.9, 0.5] = [-0.029, 0.5],
  // y = -0.058 - 0.5 + 0.25 = -0.308
  EXPECT_NEAR(wl.output()[0], 3.95, 1e-15);
  EXPECT_NEAR(wl.activation(0)[2], -0.029, 1e-15);
  EXPECT_NEAR(wl.output()[1], -0.308, 1e-15);
  EXPECT_EQ(kLeakyReluSlope, 0.01);  // F.leaky_relu's default negative_slope, as CEM-RL calls it
}

TEST(Mlp, ActivationNames) {
  EXPECT_STREQ(toString(Activation::kRelu), "relu");
  EXPECT_STREQ(toString(Activation::kTanh), "tanh");
  EXPECT_STREQ(toString(Activation::kLeakyRelu), "leaky_relu");
}

struct Case {
  int in, out, rows, r0, r1;
  std::vector<int> hidden;
};

// dL/dparams and dL/dx of L = sum_r,k c_rk y_rk over rows [r0, r1), against finite differences.
void checkBackward(const Case& c, Activation act = Activation::kRelu) {
  SCOPED_TRACE(toString(act));
  MlpT<double> net(c.in, c.hidden, c.out, act);
  Rng rng(42);
  std::vector<double> p(net.paramCount());
  net.initialize(p.data(), Init::kTorchDefault, rng);
  std::vector<double> x(static_cast<size_t>(c.rows) * c.in), coef(static_cast<size_t>(c.rows) * c.out);
  for (auto& v : x) v = rng.uniform(-2, 2);
  for (auto& v : coef) v = rng.uniform(-1, 1);
  MlpWorkspace<double> ws(net, c.rows);
  auto loss = [&]() {
    net.forward(p.data(), x.data(), c.in, c.r0, c.r1, ws);
    double l = 0;
    for (int r = c.r0; r < c.r1; ++r) {
      for (int k = 0; k < c.out; ++k) l += coef[r * c.out + k] * ws.output()[r * c.out + k];
    }
    return l;
  };
  loss();
  for (int r = c.r0; r < c.r1; ++r) {
    for (int k = 0; k < c.out; ++k) ws.outputGrad()[r * c.out + k] = coef[r * c.out + k];
  }
  std::vector<double> g(net.paramCount(), 123.0), dx(static_cast<size_t>(c.rows) * c.in, 0.0);
  net.backward(p.data(), x.data(), c.in, c.r0, c.r1, ws, g.data(), dx.data(), c.in, 0, c.in);
  test::expectGradientOk(test::checkGradient(p.data(), g.data(), p.size(), loss), "parameters");
  // input gradient of the rows in range
  std::vector<double> dxr(dx.begin() + c.r0 * c.in, dx.begin() + c.r1 * c.in);
  test::expectGradientOk(test::checkGradient(x.data() + c.r0 * c.in, dxr.data(), dxr.size(), loss), "inputs");
}

TEST(Mlp, BackwardMatchesFiniteDifferences) {
  for (Activation act : {Activation::kRelu, Activation::kTanh, Activation::kLeakyRelu}) {
    checkBackward({3, 2, 5, 0, 5, {7, 6}}, act);     // GEMM paths
    checkBackward({4, 1, 6, 0, 6, {8, 5}}, act);     // width-1 output (critic): GEMV paths
    checkBackward({3, 4, 1, 0, 1, {6}}, act);        // one row (acting): GEMV forward
    checkBackward({5, 3, 9, 2, 7, {4, 4, 3}}, act);  // a row range inside the batch, three hidden layers
    checkBackward({4, 1, 6, 1, 5, {}}, act);         // one linear layer of width 1: outer-product input gradient
    checkBackward({4, 3, 6, 1, 5, {}}, act);         // one linear layer: GEMM input gradient, row range
  }
}

// The derivative at the kink, a = 0 exactly, on a row range r0 > 0 whose neighbouring rows hold
// NaN (the bias rows, masks and column sums must touch rows [r0, r1) only), against a scalar
// evaluation of the formulas: ReLU passes 0 at the kink, leaky ReLU its slope (PyTorch's
// convention: the derivative is read from a > 0). And NaN is not masked by ReLU/leaky ReLU.
TEST(Mlp, DerivativeAtTheKinkOnARowRange) {
  const double nan = std::nan("");
  for (Activation act : {Activation::kRelu, Activation::kLeakyRelu, Activation::kTanh}) {
    SCOPED_TRACE(toString(act));
    MlpT<double> net(2, {3}, 2, act);
    std::vector<double> p(net.paramCount(), 0.0);
    double* w0 = p.data() + net.weightOffset(0);  // 3 x 2
    double* b0 = p.data() + net.biasOffset(0);
    double* w1 = p.data() + net.weightOffset(1);  // 2 x 3
    double* b1 = p.data() + net.biasOffset(1);
    // hidden unit 0: z = 0 exactly (zero weights and bias); unit 1: z = x0 + 1 > 0; unit 2: z = -2
    w0[1 * 2 + 0] = 1.0;
    b0[1] = 1.0;
    b0[2] = -2.0;
    const double w1v[6] = {0.5, -1.5, 2.0, -0.25, 0.75, 1.25};
    std::copy(w1v, w1v + 6, w1);
    b1[0] = 0.1;
    b1[1] = -0.2;
    const int n = 6, r0 = 2, r1 = 5;
    std::vector<double> x(n * 2, nan);
    const double x0[3] = {-0.5, 0.0, 0.5}, dyv[3][2] = {{1.0, -2.0}, {0.5, 0.25}, {-1.0, 3.0}};
    for (int r = r0; r < r1; ++r) {
      x[r * 2 + 0] = x0[r - r0];
      x[r * 2 + 1] = 0.3;
    }
    MlpWorkspace<double> ws(net, n);
    net.forward(p.data(), x.data(), 2, r0, r1, ws);
    for (int i = 0; i < n * 2; ++i) ws.outputGrad()[i] = nan;
    for (int r = r0; r < r1; ++r) {
      for (int k = 0; k < 2; ++k) ws.outputGrad()[r * 2 + k] = dyv[r - r0][k];
    }
    std::vector<double> g(net.paramCount(), nan), dx(n * 2, nan);
    net.backward(p.data(), x.data(), 2, r0, r1, ws, g.data(), dx.data(), 2, 0, 2);

    auto f = [&](double z) {
      if (act == Activation::kTanh) return std::tanh(z);
      return z > 0 ? z : (act == Activation::kRelu ? 0.0 : kLeakyReluSlope * z);
    };
    auto fprime = [&](double a) {
      if (act == Activation::kTanh) return 1 - a * a;
      return a > 0 ? 1.0 : (act == Activation::kRelu ? 0.0 : kLeakyReluSlope);
    };
    std::vector<double> want(net.paramCount(), 0.0);
    for (int r = r0; r < r1; ++r) {
      const double xi[2] = {x[r * 2], x[r * 2 + 1]};
      double a[3], dz[3];
      for (int j = 0; j < 3; ++j) a[j] = f(w0[j * 2] * xi[0] + w0[j * 2 + 1] * xi[1] + b0[j]);
      for (int k = 0; k < 2; ++k) {
        double y = b1[k];
        for (int j = 0; j < 3; ++j) y += w1[k * 3 + j] * a[j];
        EXPECT_NEAR(ws.output()[r * 2 + k], y, 1e-12);
        want[net.biasOffset(1) + k] += dyv[r - r0][k];
        for (int j = 0; j < 3; ++j) want[net.weightOffset(1) + k * 3 + j] += dyv[r - r0][k] * a[j];
      }
      for (int j = 0; j < 3; ++j) {
        dz[j] = fprime(a[j]) * (dyv[r - r0][0] * w1[j] + dyv[r - r0][1] * w1[3 + j]);
        want[net.biasOffset(0) + j] += dz[j];
        for (int i = 0; i < 2; ++i) want[net.weightOffset(0) + j * 2 + i] += dz[j] * xi[i];
      }
      for (int i = 0; i < 2; ++i) {
        double d = 0;
        for (int j = 0; j < 3; ++j) d += dz[j] * w0[j * 2 + i];
        EXPECT_NEAR(dx[r * 2 + i], d, 1e-12) << "row " << r;
      }
    }
    for (size_t i = 0; i < g.size(); ++i) EXPECT_NEAR(g[i], want[i], 1e-12) << i;
    // unit 0 sits exactly at the kink: no gradient through ReLU, the slope through leaky ReLU
    const double delta0 = dyv[0][0] * w1[0] + dyv[0][1] * w1[3] + dyv[1][0] * w1[0] + dyv[1][1] * w1[3] +
                          dyv[2][0] * w1[0] + dyv[2][1] * w1[3];
    if (act == Activation::kRelu) {
      EXPECT_EQ(g[net.biasOffset(0)], 0.0);
    } else {
      EXPECT_NEAR(g[net.biasOffset(0)], (act == Activation::kLeakyRelu ? kLeakyReluSlope : 1.0) * delta0, 1e-15);
    }
    // rows outside [r0, r1) were not written
    for (int r : {0, 1, 5}) EXPECT_TRUE(std::isnan(dx[r * 2])) << "row " << r;

    // a NaN input reaches the output (the activations do not mask it)
    net.forward(p.data(), x.data(), 2, 5, 6, ws);
    EXPECT_TRUE(std::isnan(ws.output()[5 * 2])) << "a NaN input was masked";
  }
}

// Control for the test above: the gradient of a tanh network is not the ReLU network's (so the
// check sees the activation) and leaky ReLU passes gradient through negative units.
TEST(Mlp, BackwardDependsOnTheActivation) {
  std::vector<std::vector<double>> grads;
  for (Activation act : {Activation::kRelu, Activation::kTanh, Activation::kLeakyRelu}) {
    MlpT<double> net(3, {6}, 1, act);
    Rng rng(17);
    std::vector<double> p(net.paramCount());
    net.initialize(p.data(), Init::kTorchDefault, rng);
    p[net.biasOffset(0)] = -100;  // hidden unit 0 is negative for every sample
    std::vector<double> x(4 * 3);
    for (auto& v : x) v = rng.uniform(-2, 2);
    MlpWorkspace<double> ws(net, 4);
    net.forward(p.data(), x.data(), 3, 0, 4, ws);
    for (int r = 0; r < 4; ++r) ws.outputGrad()[r] = 1.0;
    grads.emplace_back(net.paramCount());
    net.backward(p.data(), x.data(), 3, 0, 4, ws, grads.back().data(), nullptr, 0, 0, 0);
  }
  MlpT<double> shape(3, {6}, 1);
  // unit 0's weights (row 0 of W0) and bias: ReLU passes no gradient, leaky ReLU 0.01 of it
  for (size_t i : {size_t(0), size_t(1), size_t(2), shape.biasOffset(0)}) {
    EXPECT_EQ(grads[0][i], 0.0) << i;
    EXPECT_NE(grads[2][i], 0.0) << i;
  }
  EXPECT_NE(grads[0], grads[1]);
  EXPECT_NE(grads[0], grads[2]);
}

TEST(Mlp, InputGradientOfAColumnSubset) {
  MlpT<double> net(5, {6}, 1);
  Rng rng(5);
  std::vector<double> p(net.paramCount());
  net.initialize(p.data(), Init::kTorchDefault, rng);
  std::vector<double> x(4 * 5);
  for (auto& v : x) v = rng.uniform(-1, 1);
  MlpWorkspace<double> ws(net, 4);
  net.forward(p.data(), x.data(), 5, 0, 4, ws);
  for (int r = 0; r < 4; ++r) ws.outputGrad()[r] = 1.0;
  std::vector<double> full(4 * 5), part(4 * 2);
  net.backward(p.data(), x.data(), 5, 0, 4, ws, nullptr, full.data(), 5, 0, 5);
  net.forward(p.data(), x.data(), 5, 0, 4, ws);
  net.backward(p.data(), x.data(), 5, 0, 4, ws, nullptr, part.data(), 2, 3, 2);
  for (int r = 0; r < 4; ++r) {
    EXPECT_DOUBLE_EQ(part[r * 2 + 0], full[r * 5 + 3]);
    EXPECT_DOUBLE_EQ(part[r * 2 + 1], full[r * 5 + 4]);
  }
}

TEST(Mlp, FloatMatchesDouble) {
  for (Activation act : {Activation::kRelu, Activation::kTanh, Activation::kLeakyRelu}) {
    SCOPED_TRACE(toString(act));
    MlpT<double> nd(6, {32, 32}, 3, act);
    MlpT<float> nf(6, {32, 32}, 3, act);
    Rng rng(9);
    std::vector<double> pd(nd.paramCount());
    nd.initialize(pd.data(), Init::kTorchDefault, rng);
    std::vector<float> pf(pd.begin(), pd.end());
    std::vector<double> xd(8 * 6);
    for (auto& v : xd) v = rng.uniform(-1, 1);
    std::vector<float> xf(xd.begin(), xd.end());
    MlpWorkspace<double> wd(nd, 8);
    MlpWorkspace<float> wf(nf, 8);
    nd.forward(pd.data(), xd.data(), 6, 0, 8, wd);
    nf.forward(pf.data(), xf.data(), 6, 0, 8, wf);
    for (int i = 0; i < 24; ++i) EXPECT_NEAR(wf.output()[i], wd.output()[i], 1e-5);
  }
}

// Threads split a batch into row blocks with separate gradient buffers: the sum of the blocks'
// gradients must equal the whole batch's.
TEST(Mlp, RowBlocksSumToTheWholeBatch) {
  MlpT<double> net(4, {16, 16}, 2);
  Rng rng(11);
  std::vector<double> p(net.paramCount());
  net.initialize(p.data(), Init::kTorchDefault, rng);
  std::vector<double> x(10 * 4), dy(10 * 2);
  for (auto& v : x) v = rng.uniform(-1, 1);
  for (auto& v : dy) v = rng.uniform(-1, 1);
  MlpWorkspace<double> ws(net, 10);
  std::vector<double> whole(p.size()), a(p.size()), b(p.size());
  net.forward(p.data(), x.data(), 4, 0, 10, ws);
  std::copy(dy.begin(), dy.end(), ws.outputGrad());
  net.backward(p.data(), x.data(), 4, 0, 10, ws, whole.data(), nullptr, 0, 0, 0);
  net.forward(p.data(), x.data(), 4, 0, 4, ws);
  net.forward(p.data(), x.data(), 4, 4, 10, ws);
  std::copy(dy.begin(), dy.end(), ws.outputGrad());
  net.backward(p.data(), x.data(), 4, 0, 4, ws, a.data(), nullptr, 0, 0, 0);
  net.backward(p.data(), x.data(), 4, 4, 10, ws, b.data(), nullptr, 0, 0, 0);
  for (size_t i = 0; i < p.size(); ++i) EXPECT_NEAR(a[i] + b[i], whole[i], 1e-12);
}

// A network with Adam drives the mean squared error on one small batch to ~0.
TEST(Mlp, OverfitsOneSmallBatch) {
  MlpT<float> net(4, {64, 64}, 2);
  Rng rng(3);
  std::vector<float> p(net.paramCount()), g(net.paramCount());
  net.initialize(p.data(), Init::kTorchDefault, rng);
  const int n = 16;
  std::vector<float> x(n * 4), t(n * 2);
  for (auto& v : x) v = static_cast<float>(rng.uniform(-1, 1));
  for (auto& v : t) v = static_cast<float>(rng.uniform(-1, 1));
  MlpWorkspace<float> ws(net, n);
  AdamConfig ac;
  ac.lr = 3e-3;
  Adam adam(net.paramCount(), ac);
  double first = 0, mse = 0;
  for (int step = 0; step < 1500; ++step) {
    net.forward(p.data(), x.data(), 4, 0, n, ws);
    mse = 0;
    for (int i = 0; i < n * 2; ++i) {
      const float e = ws.output()[i] - t[i];
      mse += e * e / (n * 2);
      ws.outputGrad()[i] = 2 * e / (n * 2);
    }
    if (step == 0) first = mse;
    net.backward(p.data(), x.data(), 4, 0, n, ws, g.data(), nullptr, 0, 0, 0);
    adam.step(p.data(), g.data());
  }
  EXPECT_GT(first, 0.1);
  EXPECT_LT(mse, 1e-5);
}

}  // namespace
}  // namespace cemsac::nn
