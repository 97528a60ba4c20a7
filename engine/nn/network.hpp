#pragma once
// The "cnn4-lstm" policy network (DESIGN.md) with PyTorch semantics:
//
//   x  = frame / 255                                       [3, side, side], HWC bytes
//   e  = ReLU(conv4(ReLU(conv3(ReLU(conv2(ReLU(conv1(x))))))))  [c4, side/16, side/16]
//   f  = ReLU(W_enc flatten(e) + b_enc)                     [feature]
//   h_H = LSTM(f_1 .. f_H), zero initial state              [hidden]
//   y  = W_head h_H + b_head                                [joints]
//
// conv1 = Conv2d(3, c1, k5, s2, p2); conv2..4 = Conv2d(., ., k3, s2, p1).
// All parameters live in ONE flat vector (ParamLayout); layers read views of
// it, so Adam, checkpoints, gradient checks and ModelRecord::weights see one
// array. Engine layout differs from PyTorch's only inside the conv weights
// (OHWI instead of OIHW) and the encoder Linear's columns ((h, w, c) instead of
// (c, h, w)); EngineToTorch / TorchToEngine convert.
//
// Batches: the CNN and the LSTM input projection run once per DISTINCT frame
// (the pool); windows index pool columns (lstm.hpp), so overlapping windows of
// one demo share that work, forward and backward.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engine/nn/conv2d.hpp"
#include "engine/nn/eigen_views.hpp"
#include "engine/nn/linear.hpp"
#include "engine/nn/lstm.hpp"
#include "engine/nn/profile.hpp"
#include "engine/records.hpp"

namespace bc::nn {

/// Upper bound of every channel count, the feature and the hidden size (the
/// station's default is 128 at most); with side <= kMaxSide it keeps every
/// count of ParamLayout within int.
inline constexpr int kMaxLayerWidth = 4096;
inline constexpr int kMaxSide = 1024;

struct NetShape {
  int side = 64;  ///< input image side, pixels (a Frame is 64); divisible by 16
  int c1 = 16, c2 = 32, c3 = 64, c4 = 64;
  int feature = 128, hidden = 128, joints = 6;
  static NetShape From(const HyperParams& h);
  int EncodedSide() const { return side / 16; }
  int Flat() const { return c4 * EncodedSide() * EncodedSide(); }
  bool operator==(const NetShape&) const = default;
};

/// Offsets of each layer's parameters in the flat vector, in PyTorch's
/// state_dict order: conv1..4, encoder Linear, LSTM, head.
struct ParamLayout {
  /// Throws std::invalid_argument unless side is a multiple of 16 in
  /// 16..kMaxSide, every width is in 1..kMaxLayerWidth, joints >= 1 and the
  /// total fits int: the boundary where network sizes are checked.
  explicit ParamLayout(const NetShape& s);
  ConvShape conv[4];
  LinearShape enc, head;
  LstmShape lstm;
  int conv_offset[4] = {0, 0, 0, 0};
  int enc_offset = 0, lstm_offset = 0, head_offset = 0;
  int total = 0;
};

/// One named tensor of PyTorch's Policy state_dict, located in the
/// torch-ordered flat vector (EngineToTorch).
struct TorchTensor {
  std::string name;                 ///< e.g. "encoder.0.weight"
  std::vector<std::int64_t> shape;  ///< PyTorch shape
  int offset = 0, count = 0;        ///< floats
};
std::vector<TorchTensor> TorchTensors(const NetShape& s);

/// Reorders a flat parameter vector between engine and PyTorch layouts
/// (same length; allocates the result).
std::vector<float> EngineToTorch(const NetShape& s, std::span<const float> engine);
std::vector<float> TorchToEngine(const NetShape& s, std::span<const float> torch);

/// PyTorch's default initialisation from a local RNG: conv/linear weights and
/// biases U(-1/sqrt(fan_in), 1/sqrt(fan_in)) (kaiming_uniform with a =
/// sqrt(5)); LSTM everything U(-1/sqrt(hidden), 1/sqrt(hidden)).
std::vector<float> InitParams(const NetShape& s, std::uint64_t seed);

/// Buffer sizes of one Network instance.
struct Capacity {
  int frames = 1;      ///< distinct frames encoded at once
  int pool = 1;        ///< pool columns (>= frames; the policy keeps a ring of H)
  int windows = 1;     ///< windows run through the LSTM at once
  int steps = 20;      ///< H
  bool train = false;  ///< allocate what Backward needs
};

/// Activations and gradients for one batch chunk. All memory is allocated by
/// the constructor; Encode / Forward / Backward never allocate. Not
/// thread-safe: one instance per thread.
template <typename S>
class Network {
 public:
  Network(const NetShape& shape, const Capacity& cap);
  const NetShape& shape() const { return shape_; }
  const ParamLayout& layout() const { return layout_; }

  /// Encodes n <= cap.frames frames (each side*side*3 bytes, HWC) into pool
  /// columns [first, first + n): P = W_ih f + b_ih + b_hh.
  void Encode(const S* params, const std::uint8_t* const* frames, int n, int first = 0);
  /// Copies pool column `from` to `to` (a history filled with one frame).
  void CopyPoolColumn(int from, int to);
  /// LSTM over `windows` windows of `steps` pool columns (idx t-major, see
  /// lstm.hpp; must stay alive until Backward), then the head.
  void Forward(const S* params, const int* idx, int windows, int steps);
  /// y [joints, windows], column-major, after Forward.
  const S* Output() const { return y_.data(); }
  /// grads += dLoss/dparams given dy = dLoss/dy [joints, windows]; needs
  /// cap.train, Encode(first = 0) and Forward just before.
  void Backward(const S* params, const S* dy, S* grads);

  /// Per-layer counters (profile.hpp): every layer call adds to `profile`
  /// until SetProfile(nullptr) (the default: nothing measured).
  void SetProfile(LayerProfile* profile) { profile_ = profile; }

 private:
  NetShape shape_;
  ParamLayout layout_;
  Capacity cap_;
  Conv2d<S> conv_[4];
  bool direct_[4] = {false, false, false, false};  ///< conv2..4 computed directly
  Linear<S> enc_, head_;
  Lstm<S> lstm_;
  int frames_ = 0, windows_ = 0;
  LayerProfile* profile_ = nullptr;
  AlignedVector<S> act_[4];  // conv outputs after ReLU
  AlignedVector<S> feat_;    // [feature, F]
  AlignedVector<S> pool_;    // [4h, pool]
  AlignedVector<S> y_;       // [joints, B]
  AlignedVector<S> dact_[4], dfeat_, dpool_, dh_;
};

extern template class Network<float>;
extern template class Network<double>;

}  // namespace bc::nn
