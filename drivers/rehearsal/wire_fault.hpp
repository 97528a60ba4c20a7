#pragma once
// Faults on the wire between the station and a rehearsal's simulated SSC-32U,
// as the real board and its USB adapter have them:
//   lost-reply@S      the board's next reply from S seconds on never comes
//   garbled@S         the next reply from S on arrives with its bits damaged
//   unplug@S[+D]      the USB adapter vanishes at S and comes back D s later
//                     (default 2), under the same port name; the board keeps
//                     its pulses (its logic is powered from the servo supply)
//   brownout@S[+D]    the board resets at S: every pulse stops (the servos go
//                     limp) and it answers nothing for D s (default 0.5)
// S counts from the board's first timed move: the moment the station first
// drives the arm under control, after any bring-up.
#include <optional>
#include <string>

namespace bc::rehearsal {

enum class WireFaultKind { kLostReply, kGarbled, kUnplug, kBrownOut };

struct WireFault {
  WireFaultKind kind = WireFaultKind::kLostReply;
  double at_s = 0.0;   ///< from the first timed move
  double for_s = 0.0;  ///< unplug: time away; brown-out: reboot time; else 0
  bool operator==(const WireFault&) const = default;
};

/// "lost-reply", "garbled", "unplug", "brownout".
const char* WireFaultName(WireFaultKind kind);
/// Parses one spec as above. Empty with `why` set ("... : ...") when it is not one.
std::optional<WireFault> ParseWireFault(const std::string& spec, std::string& why);
/// The spec back, e.g. "unplug@3+2".
std::string ToString(const WireFault& f);

}  // namespace bc::rehearsal
