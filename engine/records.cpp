#include "engine/records.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace bc {
namespace {
template <typename E, std::size_t N>
std::optional<E> ParseName(std::string_view s, const std::array<std::string_view, N>& names) {
  for (std::size_t i = 0; i < N; ++i) {
    if (names[i] == s) return static_cast<E>(i);
  }
  return std::nullopt;
}
constexpr std::array<std::string_view, 4> kDemoStatusNames = {"recording", "complete", "discarded",
                                                              "cut_short"};
constexpr std::array<std::string_view, 2> kRepNames = {"delta", "position"};
constexpr std::array<std::string_view, 5> kOutcomeNames = {"running", "success", "failure",
                                                           "aborted", "estopped"};
constexpr std::array<std::string_view, 9> kReasonNames = {
    "",        "no_closure", "early_closure", "repeated_closure", "fault",
    "aborted", "estop",      "not_centred",   "not_settled"};
constexpr std::array<std::string_view, 2> kSettleOnNames = {"horns", "commands"};
}  // namespace

std::string_view ToString(DemoStatus s) { return kDemoStatusNames[static_cast<int>(s)]; }
std::optional<DemoStatus> ParseDemoStatus(std::string_view s) {
  return ParseName<DemoStatus>(s, kDemoStatusNames);
}
std::string_view ToString(ActionRep r) { return kRepNames[static_cast<int>(r)]; }
std::optional<ActionRep> ParseActionRep(std::string_view s) {
  return ParseName<ActionRep>(s, kRepNames);
}
std::string_view ToString(TrialOutcome o) { return kOutcomeNames[static_cast<int>(o)]; }
std::string_view ToString(FailureReason r) { return kReasonNames[static_cast<int>(r)]; }
std::optional<TrialOutcome> ParseTrialOutcome(std::string_view s) {
  return ParseName<TrialOutcome>(s, kOutcomeNames);
}
std::optional<FailureReason> ParseFailureReason(std::string_view s) {
  return ParseName<FailureReason>(s, kReasonNames);
}

std::string_view ToString(SettleOn s) { return kSettleOnNames[static_cast<int>(s)]; }
std::optional<SettleOn> ParseSettleOn(std::string_view s) {
  return ParseName<SettleOn>(s, kSettleOnNames);
}

bool StillImproving(const ModelRecord& m) {
  return !m.curve.empty() && m.best_epoch == m.curve.back().epoch;
}

std::string StopDescription(const TrialInfo& t) {
  char after[64];
  std::snprintf(after, sizeof after, "after %d steps (%.1f s)", t.step_count,
                t.step_count * kTickMs / 1000.0);
  const bool stopped = t.outcome == TrialOutcome::kAborted || t.outcome == TrialOutcome::kEstopped;
  if (!stopped && t.reason != FailureReason::kFault) return "";
  if (!t.fault.empty()) return t.fault;
  if (t.outcome == TrialOutcome::kEstopped) return std::string("emergency stop ") + after;
  if (t.outcome == TrialOutcome::kAborted) return std::string("by the operator ") + after;
  return "unrecorded fault";
}

std::string LoopTiming(int late_ticks, const std::optional<double>& worst_period_ms) {
  std::string out = late_ticks == 0   ? std::string("no late tick")
                    : late_ticks == 1 ? std::string("1 late tick")
                                      : std::to_string(late_ticks) + " late ticks";
  if (worst_period_ms) {
    char worst[48];
    std::snprintf(worst, sizeof worst, ", worst tick %.0f ms", *worst_period_ms);
    out += worst;
  }
  return out;
}

std::string PlacementLabel(double offset) {
  if (offset <= -1.0 + 1e-9) return "left";
  if (offset >= 1.0 - 1e-9) return "right";
  char buf[16];
  std::snprintf(buf, sizeof buf, "%+.2f", offset);
  return buf;
}

std::optional<double> ParsePlacement(std::string_view s) {
  if (s == "left") return -1.0;
  if (s == "right") return 1.0;
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty() || !std::isfinite(v) ||
      v < -1.0 || v > 1.0) {
    return std::nullopt;
  }
  return v;
}

}  // namespace bc
