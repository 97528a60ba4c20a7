#pragma once
// Where the loops put what they record. db/ implements these over SQLite;
// tests implement them in memory. Called from the loop thread only.
#include "engine/records.hpp"
#include "engine/status.hpp"

namespace bc {

/// Receives a demo tick by tick. Append must be cheap (no fsync of the whole
/// demo per tick) and durable enough that a killed process keeps every frame
/// appended before the kill.
class DemoSink {
 public:
  virtual ~DemoSink() = default;
  virtual Status Append(const FrameRecord& frame) = 0;
  /// Final status, end time, counts, rate, fault. Called once.
  virtual Status Finish(const DemoInfo& final_info) = 0;
};

/// Receives a trial step by step, then its outcome.
class TrialSink {
 public:
  virtual ~TrialSink() = default;
  virtual Status AppendStep(const TrialStep& step) = 0;
  virtual Status Finish(const TrialInfo& final_info) = 0;
};

}  // namespace bc
