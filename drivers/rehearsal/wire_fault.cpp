#include "drivers/rehearsal/wire_fault.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace bc::rehearsal {
namespace {

constexpr double kDefaultUnplugS = 2.0;
constexpr double kDefaultRebootS = 0.5;
constexpr double kMaxSeconds = 3600.0;

bool Seconds(const std::string& text, double& out) {
  const char* end = text.data() + text.size();
  const auto [p, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && p == end && std::isfinite(out) && out >= 0.0 && out <= kMaxSeconds;
}

}  // namespace

const char* WireFaultName(WireFaultKind kind) {
  switch (kind) {
    case WireFaultKind::kLostReply:
      return "lost-reply";
    case WireFaultKind::kGarbled:
      return "garbled";
    case WireFaultKind::kUnplug:
      return "unplug";
    case WireFaultKind::kBrownOut:
      return "brownout";
  }
  return "?";
}

std::optional<WireFault> ParseWireFault(const std::string& spec, std::string& why) {
  const std::size_t at = spec.find('@');
  if (at == std::string::npos) {
    why = "'" + spec + "': give KIND@SECONDS, e.g. lost-reply@2 or unplug@3+2";
    return std::nullopt;
  }
  const std::string name = spec.substr(0, at);
  WireFault f;
  bool known = false;
  for (WireFaultKind k : {WireFaultKind::kLostReply, WireFaultKind::kGarbled,
                          WireFaultKind::kUnplug, WireFaultKind::kBrownOut}) {
    if (name == WireFaultName(k)) {
      f.kind = k;
      known = true;
    }
  }
  if (!known) {
    why = "'" + name + "': not a wire fault (lost-reply, garbled, unplug, brownout)";
    return std::nullopt;
  }
  std::string when = spec.substr(at + 1);
  std::string length;
  if (const std::size_t plus = when.find('+'); plus != std::string::npos) {
    length = when.substr(plus + 1);
    when.resize(plus);
  }
  if (!Seconds(when, f.at_s)) {
    why = "'" + spec + "': the time must be seconds, 0.." + std::to_string(int(kMaxSeconds));
    return std::nullopt;
  }
  const bool lasts = f.kind == WireFaultKind::kUnplug || f.kind == WireFaultKind::kBrownOut;
  if (!length.empty() && !lasts) {
    why = "'" + spec + "': only unplug and brownout last (+SECONDS)";
    return std::nullopt;
  }
  if (lasts) {
    f.for_s = f.kind == WireFaultKind::kUnplug ? kDefaultUnplugS : kDefaultRebootS;
    if (!length.empty() && (!Seconds(length, f.for_s) || f.for_s <= 0.0)) {
      why = "'" + spec + "': the length after + must be positive seconds";
      return std::nullopt;
    }
  }
  return f;
}

std::string ToString(const WireFault& f) {
  char buf[64];
  if (f.for_s > 0.0) {
    std::snprintf(buf, sizeof buf, "%s@%g+%g", WireFaultName(f.kind), f.at_s, f.for_s);
  } else {
    std::snprintf(buf, sizeof buf, "%s@%g", WireFaultName(f.kind), f.at_s);
  }
  return buf;
}

}  // namespace bc::rehearsal
