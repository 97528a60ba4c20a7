#pragma once
// The engine's own per-layer counters: wall time and call count of each layer
// of the network, forward and backward, plus the trainer's loss, gradient
// reduction and Adam step. Off unless a caller hands a LayerProfile to the
// object it wants measured (Network::SetProfile, BatchTrainer::EnableProfile,
// Policy::EnableProfile, Adam::SetProfile); when off, a layer call costs one
// null-pointer test and no clock read. A profile is written by one thread; a
// multi-threaded owner keeps one per worker and sums them (Add).
#include <chrono>
#include <cstdint>

namespace bc::nn {

enum class Layer : int {
  kIm2col,  ///< im2col of every conv layer (forward slot)
  kCol2im,  ///< col2im of conv2..4 with the ReLU mask (backward slot)
  kConv1,   ///< GEMMs, bias and ReLU of conv1 (im2col / col2im excluded)
  kConv2,
  kConv3,
  kConv4,
  kEncoder,      ///< encoder Linear and its ReLU
  kLstmProject,  ///< LSTM input projection W_ih f (once per distinct frame)
  kLstm,         ///< the recurrence over the window (BPTT backward)
  kHead,         ///< head Linear
  kLoss,         ///< loss and dLoss/dy (forward slot)
  kGradReduce,   ///< summing the chunks' gradients (forward slot)
  kAdam,         ///< Adam step (forward slot)
  kCount
};
inline constexpr int kLayerCount = static_cast<int>(Layer::kCount);

inline const char* LayerName(Layer l) {
  static constexpr const char* kNames[kLayerCount] = {
      "im2col",       "col2im", "conv1", "conv2", "conv3",       "conv4", "encoder",
      "lstm_project", "lstm",   "head",  "loss",  "grad_reduce", "adam"};
  return kNames[static_cast<int>(l)];
}

enum class Pass : int { kForward = 0, kBackward = 1 };

struct LayerCounter {
  std::int64_t ns[2] = {0, 0};     ///< by Pass
  std::int64_t calls[2] = {0, 0};  ///< by Pass
};

struct LayerProfile {
  LayerCounter layer[kLayerCount];
  LayerCounter& operator[](Layer l) { return layer[static_cast<int>(l)]; }
  const LayerCounter& operator[](Layer l) const { return layer[static_cast<int>(l)]; }
  void Add(const LayerProfile& o) {
    for (int i = 0; i < kLayerCount; ++i)
      for (int p = 0; p < 2; ++p) {
        layer[i].ns[p] += o.layer[i].ns[p];
        layer[i].calls[p] += o.layer[i].calls[p];
      }
  }
  void Clear() { *this = LayerProfile{}; }
};

/// Adds the time from construction to destruction to one counter; does
/// nothing (no clock read) when the profile is null.
class LayerTimer {
 public:
  LayerTimer(LayerProfile* p, Layer l, Pass pass) : p_(p), l_(l), pass_(pass) {
    if (p_ != nullptr) t0_ = std::chrono::steady_clock::now();
  }
  ~LayerTimer() {
    if (p_ == nullptr) return;
    LayerCounter& c = (*p_)[l_];
    c.ns[static_cast<int>(pass_)] +=
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0_)
            .count();
    ++c.calls[static_cast<int>(pass_)];
  }
  LayerTimer(const LayerTimer&) = delete;
  LayerTimer& operator=(const LayerTimer&) = delete;

 private:
  LayerProfile* p_;
  Layer l_;
  Pass pass_;
  std::chrono::steady_clock::time_point t0_{};
};

}  // namespace bc::nn
