#include "app/common/cost_meter.hpp"

#include <chrono>

namespace bc::app {
namespace {

std::atomic<CostMeter*> g_meter{nullptr};

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

CostMeter* ActiveCostMeter() { return g_meter.load(std::memory_order_relaxed); }
void SetActiveCostMeter(CostMeter* meter) { g_meter.store(meter); }

CostScope::CostScope(Cost c) : meter_(ActiveCostMeter()), cost_(c) {
  if (meter_ != nullptr) start_ns_ = NowNs();
}

CostScope::~CostScope() {
  if (meter_ != nullptr) meter_->Add(cost_, NowNs() - start_ns_);
}

}  // namespace bc::app
