#include "engine/queued_sink.hpp"

namespace bc {

QueuedDemoSink::QueuedDemoSink(DemoSink& inner, int capacity)
    : inner_(inner), queue_(capacity, [this](const FrameRecord& f) { return inner_.Append(f); }) {}

Status QueuedDemoSink::Append(const FrameRecord& frame) { return queue_.Push(frame); }

Status QueuedDemoSink::Finish(const DemoInfo& final_info) {
  const Status written = queue_.Drain();  // frames first, then the demo's end
  if (written.ok()) return inner_.Finish(final_info);
  // The loop may have ended before it heard of the refused frame.
  DemoInfo info = final_info;
  if (info.status == DemoStatus::kComplete) info.status = DemoStatus::kCutShort;
  if (info.fault.empty()) info.fault = written.what();
  const Status finished = inner_.Finish(info);
  return finished.ok() ? written : finished;
}

QueuedTrialSink::QueuedTrialSink(TrialSink& inner, int capacity)
    : inner_(inner),
      queue_(capacity, [this](const TrialStep& s) { return inner_.AppendStep(s); }) {}

Status QueuedTrialSink::AppendStep(const TrialStep& step) { return queue_.Push(step); }

Status QueuedTrialSink::Finish(const TrialInfo& final_info) {
  const Status written = queue_.Drain();  // steps first, then the score
  if (written.ok()) return inner_.Finish(final_info);
  // As RunTrial scores a trial a step of which the sink refused.
  TrialInfo info = final_info;
  if (info.fault.empty()) {
    info.fault = written.what();
    if (info.outcome == TrialOutcome::kSuccess || info.outcome == TrialOutcome::kFailure) {
      info.outcome = TrialOutcome::kFailure;
      info.reason = FailureReason::kFault;
    }
  }
  const Status finished = inner_.Finish(info);
  return finished.ok() ? written : finished;
}

}  // namespace bc
