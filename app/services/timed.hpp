#pragma once
// Camera and sinks that add their time to the active cost meter
// (app/common/cost_meter.hpp), for `bench`'s sweep cost model. Used by the
// recording and trial services only.
#include "app/common/cost_meter.hpp"
#include "engine/camera.hpp"
#include "engine/sinks.hpp"

namespace bc::app {

/// A camera whose grabs count as `cost` (rendering, in the simulator).
class TimedCamera final : public Camera {
 public:
  TimedCamera(Camera& inner, Cost cost) : inner_(inner), cost_(cost) {}
  Status Grab(Frame& out) override {
    const CostScope scope(cost_);
    return inner_.Grab(out);
  }
  std::string Describe() const override { return inner_.Describe(); }

 private:
  Camera& inner_;
  Cost cost_;
};

class TimedDemoSink final : public DemoSink {
 public:
  explicit TimedDemoSink(DemoSink& inner) : inner_(inner) {}
  Status Append(const FrameRecord& frame) override {
    const CostScope scope(Cost::kPoolStore);
    return inner_.Append(frame);
  }
  Status Finish(const DemoInfo& final_info) override {
    const CostScope scope(Cost::kPoolStore);
    return inner_.Finish(final_info);
  }

 private:
  DemoSink& inner_;
};

class TimedTrialSink final : public TrialSink {
 public:
  explicit TimedTrialSink(TrialSink& inner) : inner_(inner) {}
  Status AppendStep(const TrialStep& step) override {
    const CostScope scope(Cost::kTrialStore);
    return inner_.AppendStep(step);
  }
  Status Finish(const TrialInfo& final_info) override {
    const CostScope scope(Cost::kTrialStore);
    return inner_.Finish(final_info);
  }

 private:
  TrialSink& inner_;
};

}  // namespace bc::app
