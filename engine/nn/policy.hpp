#pragma once
// The trained policy in the 10 Hz trial loop. Keeps a ring of the last H
// frames' LSTM input projections, so a step encodes only the newest frame,
// then runs the LSTM over the history from zero state (as in training) and
// the head. The history starts as the first frame repeated H times: call
// Reset(first) and then Step(first, ...) on the first tick; that step sees
// the same window as training window t = 0.
#include <vector>

#include "engine/nn/network.hpp"
#include "engine/nn/windows.hpp"
#include "engine/records.hpp"
#include "engine/status.hpp"

namespace bc::nn {

class Policy {
 public:
  /// Copies the weights and allocates every buffer; Reset and Step never
  /// allocate. Throws std::invalid_argument when the weights do not fit the
  /// hyper-parameters. Not thread-safe.
  explicit Policy(const ModelRecord& model);

  void Reset(const Frame& first);
  /// next = the predicted a[t+1] (radians): current + delta or the position.
  /// A non-finite output is a fault and leaves `next` unchanged.
  Status Step(const Frame& newest, const Joints& current, Joints& next);
  int history() const { return history_; }

  /// Per-layer counters of Reset and Step (profile.hpp); off by default.
  void EnableProfile(bool on) {
    profile_.Clear();
    net_.SetProfile(on ? &profile_ : nullptr);
  }
  const LayerProfile& profile() const { return profile_; }

 private:
  ActionRep rep_;
  Normalisation norm_;
  int history_;
  AlignedVector<float> weights_;
  Network<float> net_;
  int head_ = 0;          // ring column that receives the next frame
  std::vector<int> idx_;  // [H], oldest first
  LayerProfile profile_;
};

/// Per-step predictions over a stored demo as the trial loop would make them
/// (Reset(frame 0), then Step per frame with the demo's recorded a[t]):
/// element t predicts a[t+1]. A fault throws std::runtime_error naming the step.
std::vector<Joints> PredictDemo(const ModelRecord& model, const DemoData& demo);

}  // namespace bc::nn
