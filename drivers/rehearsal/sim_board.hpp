#pragma once
// A simulated SSC-32U on a pseudo-terminal, for rehearsing the real arm: the
// station's own SSC-32U driver (drivers/ssc32) opens the port like a
// /dev/ttyUSB0 and drives the simulator's servos through it.
//
// What it models of the board (SSC-32U User Guide, firmware 2.50USB):
// - the wire: every byte takes 10 bit times at the baud rate in each
//   direction (full duplex), and a reply starts `reply_latency` after the CR
//   of its command was received;
// - group moves "#<ch>P<us>...T<ms>": each pulse ramps linearly over T; a
//   channel's first move after power-up (or after P0) jumps, as the board
//   cannot time it; pulses clamp to 500..2500 us; "P0" stops the pulse;
// - QP (one byte per channel, pulse / 10), Q ('+' moving, '.' done), VER,
//   R<n>, SS, STOP <ch>; ESC drops the line received so far;
// - power-up with every channel off (no pulse);
// - the faults of wire_fault.hpp, each logged with its time.
// The servos behind it are a sim::SimArm (its horns lag and overshoot): each
// channel's pulse becomes its joint's angle through `servos`, the servos'
// true mapping, which the station's calibration may or may not match.
#include <array>
#include <chrono>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "drivers/rehearsal/wire_fault.hpp"
#include "drivers/sim/sim_arm.hpp"
#include "drivers/ssc32/calibration.hpp"

namespace bc::rehearsal {

inline constexpr const char* kBoardVersion = "SSC32-V2.50USB";

struct BoardOptions {
  int baud = 9600;  ///< as the board ships; 38400 or 115200 by its button
  /// From a command's CR to its reply's first bit (an assumption: the guide
  /// gives none; the board answers from its main loop).
  std::chrono::microseconds reply_latency{500};
  std::vector<WireFault> faults;
  /// The servos' true pulse <-> angle mapping (channels, centres, scales).
  ssc32::Calibration servos = ssc32::Calibration::Default();
};

/// Not copyable. The board's thread touches the servos only under
/// `world_mutex`, which every reader of the simulated world (camera, judge,
/// operator) holds too.
class SimBoard {
 public:
  /// Opens the pty and a stable port name for it (a symlink in a private
  /// folder, as /dev/serial/by-id is). Throws std::runtime_error.
  SimBoard(BoardOptions options, std::mutex& world_mutex);
  ~SimBoard();
  SimBoard(const SimBoard&) = delete;
  SimBoard& operator=(const SimBoard&) = delete;

  /// The port the driver opens; it survives an unplug (points at the new pty).
  const std::string& port() const { return link_; }
  const BoardOptions& options() const { return options_; }
  /// The servos the board drives from now on (the caller holds world_mutex).
  void Attach(sim::SimArm* servos);

  /// The pulse channel `ch` sends now, us (0: none).
  int Pulse(int ch) const;
  /// Every command line received (no CR), in order.
  std::vector<std::string> Lines() const;
  /// What the faults did, one line each: "2.00 s: lost the reply to 'QP0 ...'".
  std::vector<std::string> Events() const;
  /// Seconds since the first timed move (negative before it).
  double SecondsArmed() const;
  /// True while the USB adapter is away or the board reboots.
  bool Away() const;

 private:
  using Clock = std::chrono::steady_clock;
  struct Channel {
    double start = 0, target = 0;  // us; 0 = no pulse
    Clock::time_point t0{};
    double duration_ms = 0;
  };
  struct Pending {
    WireFault fault;
    bool started = false;
  };

  void Run();
  void OpenPtyLocked();
  void ClosePtyLocked();
  void ApplyFaultsLocked(Clock::time_point now);
  void ReceiveLocked(char c, Clock::time_point t);
  void HandleLineLocked(const std::string& line, Clock::time_point t);
  void MoveLocked(const std::vector<std::pair<long, long>>& moves, long time_ms,
                  Clock::time_point t);
  void StopChannelLocked(long ch, Clock::time_point t);
  void ReplyLocked(std::string bytes, const std::string& line, Clock::time_point t);
  double PositionLocked(int ch, Clock::time_point t) const;
  void LogLocked(Clock::time_point t, const std::string& what);
  /// The joint `ch` drives, or -1.
  int JointOn(long ch) const;

  BoardOptions options_;
  std::mutex& world_mutex_;
  std::chrono::nanoseconds byte_time_;
  std::string dir_, link_;

  mutable std::mutex mutex_;  // guards everything below
  int master_ = -1, slave_ = -1;
  sim::SimArm* servos_ = nullptr;  // read and driven under world_mutex_
  std::array<Channel, 32> channels_{};
  std::array<long, 256> registers_{};
  std::string line_;
  std::vector<std::string> lines_;
  std::deque<std::pair<Clock::time_point, char>> inbox_, outbox_;
  Clock::time_point in_wire_{}, out_wire_{};
  std::vector<Pending> faults_;
  bool drop_reply_ = false, garble_reply_ = false;
  Clock::time_point away_until_{};
  bool unplugged_ = false, rebooting_ = false;
  bool armed_ = false;
  Clock::time_point armed_at_{};
  std::vector<std::string> events_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace bc::rehearsal
