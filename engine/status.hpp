#pragma once
// Status values for the 10 Hz loops (STYLE.md habit 4): a driver fault inside a
// loop is a value that stops the arm and is recorded, never an exception that
// unwinds past the loop. Setup and I/O outside the loops throw instead.
//
// Like ros2_control's return_type, a status carries a code and callers decide
// on the code alone; the text is for the operator and the store, and no
// decision ever matches it.
#include <string>
#include <string_view>
#include <utility>

namespace bc {

enum class StatusCode {
  kOk,
  kFault,         ///< any other fault (a driver, the camera, the policy)
  kTimeout,       ///< no answer in time (a reply deadline, the demo's tick limit)
  kDisconnected,  ///< the device is gone (USB unplugged, port closed); only a reconnect helps
  kGarbled,       ///< an answer came but made no sense
  kNonFinite,     ///< NaN or infinity where a joint position or target belongs
  kStore,         ///< the store refused a write
  kInterrupted,   ///< the operator or a signal asked the loop to end
  kEstop,         ///< the emergency stop is latched, or stopping the arm failed
  kInactive,      ///< the arm is not active (lifecycle): it takes no command
  kBusy,          ///< the rig is running another job
};

/// "ok", "timeout", "disconnected", ... (logs and tests).
constexpr std::string_view ToString(StatusCode c) {
  switch (c) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kFault:
      return "fault";
    case StatusCode::kTimeout:
      return "timeout";
    case StatusCode::kDisconnected:
      return "disconnected";
    case StatusCode::kGarbled:
      return "garbled";
    case StatusCode::kNonFinite:
      return "non-finite";
    case StatusCode::kStore:
      return "store";
    case StatusCode::kInterrupted:
      return "interrupted";
    case StatusCode::kEstop:
      return "e-stop";
    case StatusCode::kInactive:
      return "inactive";
    case StatusCode::kBusy:
      return "busy";
  }
  return "?";
}

class Status {
 public:
  Status() = default;  ///< ok
  static Status Ok() { return {}; }
  /// A fault of no more specific kind (StatusCode::kFault).
  static Status Fault(std::string what) { return Status(StatusCode::kFault, std::move(what)); }
  /// A fault of kind `code` (not kOk).
  static Status Fault(StatusCode code, std::string what) {
    return Status(code == StatusCode::kOk ? StatusCode::kFault : code, std::move(what));
  }

  bool ok() const { return code_ == StatusCode::kOk; }
  explicit operator bool() const { return ok(); }
  StatusCode code() const { return code_; }
  const std::string& what() const { return what_; }

 private:
  Status(StatusCode code, std::string what) : code_(code), what_(std::move(what)) {}
  StatusCode code_ = StatusCode::kOk;
  std::string what_;
};

}  // namespace bc
