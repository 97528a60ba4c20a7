#include "drivers/ssc32/ssc32_arm.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <thread>

#include "engine/safety.hpp"

namespace bc::ssc32 {
namespace {

constexpr std::size_t kMaxVersionReply = 64;

std::string Hex(unsigned char c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02x", c);
  return buf;
}

void AppendInt(std::string& s, int v) { s += std::to_string(v); }

}  // namespace

Ssc32Arm::Ssc32Arm(Ssc32Options options) : options_(std::move(options)) {
  options_.calibration.Validate("(options)");
  if (options_.move_time_ms <= 0) throw Ssc32Error("ssc32: move_time_ms must be positive");
  for (int us : options_.max_step_us) {
    if (us <= 0) throw Ssc32Error("ssc32: max_step_us must be positive");
  }
  Connect();
}

void Ssc32Arm::Connect() {
  const std::string who = "ssc32 " + options_.port;
  port_.reset();
  vanished_.clear();
  try {
    port_ = std::make_unique<SerialPort>(options_.port, options_.baud);
  } catch (const SerialError& e) {
    throw Ssc32Error(e.what());
  }
  port_->DiscardInput();
  // ESC drops whatever the board holds of a line an unplug cut off, and the
  // CR ends it, so "VER" can never complete a half-sent move.
  Status s = port_->Write("\x1b\rVER\r", options_.reply_timeout);
  if (s) s = port_->ReadUntil('\r', kMaxVersionReply, reply_, options_.reply_timeout);
  if (!s) {
    port_.reset();
    throw Ssc32Error(who + ": no SSC-32 answering VER (" + s.what() + "); check power, cable and " +
                     "that " + std::to_string(options_.baud) + " baud matches the board");
  }
  while (!reply_.empty() && (reply_.back() == '\r' || reply_.back() == '\n')) reply_.pop_back();
  if (reply_.rfind("SSC32", 0) != 0) {
    port_.reset();
    throw Ssc32Error(who + ": VER reply is not an SSC-32's (garbled reply, " +
                     std::to_string(reply_.size()) + " bytes)");
  }
  firmware_ = reply_;
  // A new connection adopts what the board drives now, whatever the last one sent.
  commanded_ = ramp_from_ = Pulses{};
  Pulses pulses{};
  if (Status q = QueryPulsesLocked(pulses); !q) {
    port_.reset();
    throw Ssc32Error(who + ": QP read-back failed: " + q.what());
  }
  // A channel reading a pulse is driven (the board kept it across the
  // reconnect): its moves are timed. One reading 0 needs BringUp.
  commanded_ = ramp_from_ = pulses;
}

Status Ssc32Arm::Fault(const Status& cause, const std::string& context) {
  if (cause.code() == StatusCode::kDisconnected) {
    vanished_ = cause.what();
    port_.reset();  // the fd is dead; only Reconnect brings it back
  }
  return Status::Fault(cause.code(), "ssc32 " + options_.port + ": " + cause.what() + context);
}

Status Ssc32Arm::Garbled(const std::string& what) {
  return Status::Fault(StatusCode::kGarbled, "ssc32 " + options_.port + ": " + what);
}

Status Ssc32Arm::PortClosed(const std::string& what) const {
  return Status::Fault(StatusCode::kDisconnected,
                       "ssc32 " + options_.port + ": " + what + " (" + vanished_ + ")");
}

Status Ssc32Arm::QueryPulsesLocked(Pulses& out) {
  if (!port_) return PortClosed("port closed");
  // All channels in one line: the board answers one byte per QP, in order.
  std::string query;
  for (int j = 0; j < kJointCount; ++j) {
    if (j > 0) query += ' ';
    query += "QP";
    AppendInt(query, options_.calibration.Channel(j));
  }
  query += '\r';
  port_->DiscardInput();  // a late reply to an earlier query must not be taken for this one
  if (Status s = port_->Write(query, options_.reply_timeout); !s) return Fault(s);
  if (Status s = port_->ReadExact(kJointCount, reply_, options_.reply_timeout); !s) {
    return Fault(s, " to QP");
  }
  for (int j = 0; j < kJointCount; ++j) {
    const auto b = static_cast<unsigned char>(reply_[j]);
    const int pulse = b * 10;
    if (b != 0 && (pulse < kBoardMinPulseUs || pulse > kBoardMaxPulseUs)) {
      return Garbled("garbled reply to QP (byte " + Hex(b) + " for " + std::string(kJointNames[j]) +
                     " is no pulse)");
    }
    out[j] = pulse;
  }
  if (port_->InputPending()) return Garbled("garbled reply to QP (more bytes than channels)");
  // A channel this connection drove that now sends no pulse: the board has
  // reset (a brown-out of its logic supply, or a watchdog). Its next move
  // would be a first move at full speed whatever T says, so the channel
  // counts as not driven again: Write is refused until BringUp.
  std::string lost;
  for (int j = 0; j < kJointCount; ++j) {
    if (out[j] != 0 || commanded_[j] == 0) continue;
    commanded_[j] = ramp_from_[j] = 0;
    lost += std::string(lost.empty() ? "" : ", ") + std::string(kJointNames[j]);
  }
  if (!lost.empty()) {
    return Status::Fault("ssc32 " + options_.port + ": the board stopped the pulse of " + lost +
                         " that it was driving (it reset: a brown-out?); the servos are limp: "
                         "bring the arm up from its park pose again (Home)");
  }
  return Status::Ok();
}

Status Ssc32Arm::CheckRampLocked(const Pulses& qp) {
  const Calibration& cal = options_.calibration;
  for (int j = 0; j < kJointCount; ++j) {
    if (commanded_[j] == 0 || qp[j] == 0) continue;  // undriven: Read names it
    // The board ramps from ramp_from_ to commanded_ (or stopped on the way);
    // QP truncates to 10 us, and one step of lag is allowed.
    const int step =
        std::min(options_.max_step_us[j],
                 static_cast<int>(std::ceil(options_.limits.max_step[j] / cal.RadiansPerUs(j))));
    const int tolerance = 10 + step;
    const int lo = std::min(ramp_from_[j], commanded_[j]) - tolerance;
    const int hi = std::max(ramp_from_[j], commanded_[j]) + tolerance;
    if (qp[j] < lo || qp[j] > hi) {
      return Garbled("garbled reply to QP (" + std::string(kJointNames[j]) + " reads " +
                     std::to_string(qp[j]) + " us, commanded " + std::to_string(commanded_[j]) +
                     " us: a shifted or late reply)");
    }
  }
  return Status::Ok();
}

void Ssc32Arm::CommandedLocked(int j, int pulse) {
  ramp_from_[j] = commanded_[j] == 0 ? pulse : commanded_[j];
  commanded_[j] = pulse;
}

std::string Ssc32Arm::UndrivenLocked() const {
  std::string undriven;
  for (int j = 0; j < kJointCount; ++j) {
    if (commanded_[j] != 0) continue;
    if (!undriven.empty()) undriven += ", ";
    undriven += std::string(kJointNames[j]) + " (channel " +
                std::to_string(options_.calibration.Channel(j)) + ")";
  }
  return undriven;
}

bool Ssc32Arm::NeedsBringUp() const {
  std::lock_guard lock(mutex_);
  return !UndrivenLocked().empty();
}

int Ssc32Arm::RefineLocked(int j, int qp_pulse) const {
  if (qp_pulse == 0) return 0;
  // QP quantises to 10 us (truncating). Once the servo has arrived, the exact
  // commanded pulse is the answer (the state is the commanded position); on
  // the way, the middle of the 10 us bin is off by 5 us at most.
  if (commanded_[j] != 0 && commanded_[j] / 10 == qp_pulse / 10) return commanded_[j];
  return qp_pulse + 5;
}

Status Ssc32Arm::ReadPulses(Pulses& out) {
  std::lock_guard lock(mutex_);
  return QueryPulsesLocked(out);
}

Status Ssc32Arm::QueryLine(const std::string& command, std::string& reply) {
  std::lock_guard lock(mutex_);
  if (!port_) return PortClosed("port closed");
  port_->DiscardInput();
  if (Status s = port_->Write(command + "\r", options_.reply_timeout); !s) return Fault(s);
  if (Status s = port_->ReadUntil('\r', kMaxVersionReply * 2, reply_, options_.reply_timeout); !s) {
    return Fault(s, " to " + command);
  }
  reply = reply_;
  while (!reply.empty() && (reply.back() == '\r' || reply.back() == '\n')) reply.pop_back();
  return Status::Ok();
}

Status Ssc32Arm::Read(Joints& out) {
  std::lock_guard lock(mutex_);
  Pulses pulses{};
  if (Status s = QueryPulsesLocked(pulses); !s) return s;
  if (Status s = CheckRampLocked(pulses); !s) return s;
  const Calibration& cal = options_.calibration;
  std::string undriven;
  Joints read{};
  for (int j = 0; j < kJointCount; ++j) {
    if (pulses[j] == 0) {
      if (!undriven.empty()) undriven += ", ";
      undriven += std::string(kJointNames[j]) + " (channel " + std::to_string(cal.Channel(j)) + ")";
      continue;
    }
    read[j] = cal.PulseToAngle(j, RefineLocked(j, pulses[j]));
  }
  if (!undriven.empty()) {
    return Status::Fault("ssc32 " + options_.port + ": not driven (pulse off): " + undriven +
                         "; bring the arm up from its park pose first (Home)");
  }
  out = read;
  return Status::Ok();
}

Status Ssc32Arm::SendMoveLocked(const Pulses& pulses, std::optional<int> time_ms) {
  if (!port_) return PortClosed("port closed");
  std::string line;
  for (int j = 0; j < kJointCount; ++j) {
    if (pulses[j] == 0 && time_ms) continue;  // a timed move never releases a servo
    line += '#';
    AppendInt(line, options_.calibration.Channel(j));
    line += 'P';
    AppendInt(line, pulses[j]);
  }
  if (time_ms) {
    line += 'T';
    AppendInt(line, *time_ms);
  }
  line += '\r';
  if (Status s = port_->Write(line, options_.reply_timeout); !s) return Fault(s);
  last_command_ = line;
  return Status::Ok();
}

Status Ssc32Arm::Write(const Joints& target) {
  std::lock_guard lock(mutex_);
  if (const std::string undriven = UndrivenLocked(); !undriven.empty()) {
    // The first move of a channel runs at full speed from wherever the limp
    // servo is: only BringUp, after the operator confirmed, may make it.
    return Status::Fault("ssc32 " + options_.port + ": not brought up: " + undriven +
                         " (no pulse yet); home the arm from its park pose first");
  }
  const Calibration& cal = options_.calibration;
  // Stepped from what was commanded, never from the read-back: a late or
  // shifted reply cannot move the base of the next step.
  Joints from{};
  for (int j = 0; j < kJointCount; ++j) from[j] = cal.PulseToAngle(j, commanded_[j]);
  const Joints clamped = SafetyClamp(target, from, options_.limits);
  Pulses pulses{};
  for (int j = 0; j < kJointCount; ++j) {
    const int cap = options_.max_step_us[j];
    pulses[j] =
        std::clamp(cal.AngleToPulse(j, clamped[j]), commanded_[j] - cap, commanded_[j] + cap);
  }
  if (Status s = SendMoveLocked(pulses, options_.move_time_ms); !s) return s;
  for (int j = 0; j < kJointCount; ++j) CommandedLocked(j, pulses[j]);
  return Status::Ok();
}

Status Ssc32Arm::BringUp(const std::function<bool()>& cancelled) {
  const std::optional<Pulses>& park = options_.calibration.park();
  if (!park) {
    return Status::Fault("ssc32 " + options_.port +
                         ": the calibration has no park pose (park_us); record one with "
                         "`bcstation calibrate` (park) before bringing the arm up");
  }
  for (int j : kBringUpOrder) {
    if (cancelled && cancelled()) {
      return Status::Fault(
          StatusCode::kEstop,
          "ssc32 " + options_.port + ": bring-up stopped before " + std::string(kJointNames[j]));
    }
    {
      std::lock_guard lock(mutex_);
      if (commanded_[j] != 0) continue;  // driven already: Write moves it, timed
      if (!port_) return PortClosed("port closed");
      const std::string line = "#" + std::to_string(options_.calibration.Channel(j)) + "P" +
                               std::to_string((*park)[j]) + "\r";
      if (Status s = port_->Write(line, options_.reply_timeout); !s) return Fault(s);
      last_command_ = line;
      CommandedLocked(j, (*park)[j]);
    }
    if (options_.pause) {
      options_.pause(options_.bring_up_pause);
    } else {
      std::this_thread::sleep_for(options_.bring_up_pause);
    }
  }
  return Status::Ok();
}

Status Ssc32Arm::EmergencyStop() {
  std::lock_guard lock(mutex_);
  if (!port_) return PortClosed("cannot stop, the board keeps its last pulses; port closed");
  // STOP halts a channel at the pulse it is sending now (SSC-32U manual,
  // "Miscellaneous Register Commands"); it stays powered, so the pose holds.
  std::string stops;
  for (int j = 0; j < kJointCount; ++j) {
    stops += "STOP ";
    AppendInt(stops, options_.calibration.Channel(j));
    stops += '\r';
  }
  if (Status s = port_->Write(stops, options_.reply_timeout); !s) return Fault(s);
  // Then command the read-back pulses without T, so an older timed move cannot
  // resume and a board that lacks STOP holds as well. Undriven channels stay off.
  // A read-back off the ramp is not commanded: the board holds where STOP left it.
  Pulses here{};
  Status q = QueryPulsesLocked(here);
  if (q) q = CheckRampLocked(here);
  if (!q) return Status::Fault(q.code(), q.what() + " (STOP was sent)");
  for (int j = 0; j < kJointCount; ++j) here[j] = RefineLocked(j, here[j]);
  if (Status s = SendMoveLocked(here, std::nullopt); !s) return s;
  for (int j = 0; j < kJointCount; ++j) commanded_[j] = ramp_from_[j] = here[j];
  return Status::Ok();
}

Status Ssc32Arm::ReleaseServos() {
  std::lock_guard lock(mutex_);
  Pulses off{};
  if (Status s = SendMoveLocked(off, std::nullopt); !s) return s;
  commanded_ = ramp_from_ = off;  // a released servo's next move is a first move again
  return Status::Ok();
}

int Ssc32Arm::JointOnChannel(int channel) const {
  int joint = -1;
  for (int j = 0; j < kJointCount; ++j) {
    if (options_.calibration.Channel(j) == channel) joint = j;
  }
  return joint;
}

bool Ssc32Arm::ChannelDrivenLocked(int channel) const {
  if (channel < 0 || channel >= kBoardChannels) return false;
  const int joint = JointOnChannel(channel);
  return joint >= 0 ? commanded_[joint] != 0 : driven_other_.test(channel);
}

bool Ssc32Arm::ChannelDriven(int channel) const {
  std::lock_guard lock(mutex_);
  return ChannelDrivenLocked(channel);
}

Status Ssc32Arm::MoveChannel(int channel, int pulse_us, int time_ms) {
  std::lock_guard lock(mutex_);
  if (!port_) return PortClosed("port closed");
  if (channel < 0 || channel >= kBoardChannels || pulse_us < kBoardMinPulseUs ||
      pulse_us > kBoardMaxPulseUs) {
    return Status::Fault("ssc32: channel " + std::to_string(channel) + " pulse " +
                         std::to_string(pulse_us) + " us is outside the board's range");
  }
  std::string line = "#";
  AppendInt(line, channel);
  line += 'P';
  AppendInt(line, pulse_us);
  const int joint = JointOnChannel(channel);
  // Per channel, as the board tracks it: only a driven channel's move can be timed.
  if (time_ms > 0 && ChannelDrivenLocked(channel)) {
    line += 'T';
    AppendInt(line, time_ms);
  }
  line += '\r';
  if (Status s = port_->Write(line, options_.reply_timeout); !s) return Fault(s);
  last_command_ = line;
  if (joint >= 0) {
    CommandedLocked(joint, pulse_us);
  } else {
    driven_other_.set(channel);
  }
  return Status::Ok();
}

Status Ssc32Arm::QueryMoving(bool& moving) {
  std::lock_guard lock(mutex_);
  if (!port_) return PortClosed("port closed");
  port_->DiscardInput();
  if (Status s = port_->Write("Q\r", options_.reply_timeout); !s) return Fault(s);
  if (Status s = port_->ReadExact(1, reply_, options_.reply_timeout); !s) return Fault(s, " to Q");
  if (reply_[0] != '+' && reply_[0] != '.') {
    return Garbled("garbled reply to Q (byte " + Hex(static_cast<unsigned char>(reply_[0])) + ")");
  }
  moving = reply_[0] == '+';
  return Status::Ok();
}

Status Ssc32Arm::Reconnect() {
  std::lock_guard lock(mutex_);
  try {
    Connect();
  } catch (const Ssc32Error& e) {
    return Status::Fault(StatusCode::kDisconnected, e.what());
  }
  return Status::Ok();
}

std::string Ssc32Arm::Describe() const {
  std::lock_guard lock(mutex_);
  return "ssc32 " + options_.port + " " + std::to_string(options_.baud) + " baud " + firmware_ +
         " calibration " + options_.calibration.Hash();
}

}  // namespace bc::ssc32
