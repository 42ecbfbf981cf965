// Lstm: a single-layer LSTM over a sequence, batch first, PyTorch's
// nn.LSTM(input, hidden, batch_first=True) with an initial state (h0, c0).
//
//   x [N, T, I], h0 / c0 [N, H]  ->  y [N, T, H] (the hidden state at every step)
//   weight_ih_l0 [4H, I], weight_hh_l0 [4H, H], bias_ih_l0 [4H], bias_hh_l0 [4H]
//   gates in PyTorch's order i, f, g, o:
//     i = sig(.), f = sig(.), g = tanh(.), o = sig(.),  c' = f c + i g,  h' = o tanh(c')
//
// Backward is backpropagation through time; it returns dx and fills dh0 / dc0.
// Forward keeps a pointer to x (alive and unchanged until Backward).
// Thread-safety: not thread-safe.
#ifndef FEDEC_COMMON_NN_LSTM_H_
#define FEDEC_COMMON_NN_LSTM_H_

#include <string>
#include <vector>

#include "common/nn/random.h"
#include "common/nn/tensor.h"

namespace fedec::nn {

class Lstm {
 public:
  // Tensors "<name>.weight_ih_l0", ".weight_hh_l0", ".bias_ih_l0", ".bias_hh_l0".
  Lstm(const std::string& name, int input_size, int hidden_size);

  // PyTorch's default: every tensor uniform in +-1/sqrt(H).
  void Initialize(Rng* rng);
  void CollectParameters(std::vector<Parameter*>* out);

  const Tensor& Forward(const Tensor& x, const Tensor& h0, const Tensor& c0);
  // REQUIRES: dy is [N, T, H]. Returns dx; dh0() / dc0() hold the state gradients.
  const Tensor& Backward(const Tensor& dy);
  const Tensor& dh0() const { return dh0_; }
  const Tensor& dc0() const { return dc0_; }

  Parameter weight_ih;
  Parameter weight_hh;
  Parameter bias_ih;
  Parameter bias_hh;

 private:
  int input_, hidden_;
  const Tensor* x_ = nullptr;
  Tensor h0_, c0_;
  Tensor gates_;  // [T, N, 4H], after their nonlinearities.
  Tensor cells_;  // [T, N, H], c_t.
  Tensor hs_;     // [T, N, H], h_t.
  Tensor y_;
  Tensor dx_, dh0_, dc0_;
  Tensor dgates_;  // [N, T, 4H], pre-activation gradients.
};

}  // namespace fedec::nn

#endif  // FEDEC_COMMON_NN_LSTM_H_
