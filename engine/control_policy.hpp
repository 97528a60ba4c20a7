#pragma once
#include "engine/status.hpp"
#include "engine/types.hpp"

namespace bc {

/// What the trial loop runs: a learned policy (nn::Policy) or, in tests, a
/// scripted one. Not thread-safe; one instance per trial.
class ControlPolicy {
 public:
  virtual ~ControlPolicy() = default;
  /// Start a trial: the history becomes `first` repeated H times.
  virtual Status Reset(const Frame& first) = 0;
  /// Append `newest` to the history and produce the next joint target a[t+1]
  /// (radians) given the current joints a[t]. A non-finite output is a fault.
  virtual Status Act(const Frame& newest, const Joints& current, Joints& target) = 0;
};

}  // namespace bc
