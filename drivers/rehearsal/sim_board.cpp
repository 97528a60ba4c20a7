#include "drivers/rehearsal/sim_board.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>

namespace bc::rehearsal {
namespace {

constexpr std::size_t kLineMax = 512;  ///< the board's command buffer; beyond it bytes are lost
constexpr unsigned char kGarbleMask = 0xa5;

long Number(const std::string& s, std::size_t& i) {
  while (i < s.size() && s[i] == ' ') ++i;
  const std::size_t start = i;
  while (i < s.size() && i - start < 9 && std::isdigit(static_cast<unsigned char>(s[i]))) ++i;
  return start == i ? -1 : std::strtol(s.substr(start, i - start).c_str(), nullptr, 10);
}

std::string Printable(const std::string& line) {
  std::string out;
  for (char c : line.substr(0, 60)) out += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  return line.size() > 60 ? out + "..." : out;
}

}  // namespace

SimBoard::SimBoard(BoardOptions options, std::mutex& world_mutex)
    : options_(std::move(options)),
      world_mutex_(world_mutex),
      byte_time_(std::chrono::nanoseconds(10'000'000'000LL / std::max(1, options_.baud))) {
  options_.servos.Validate("(rehearsal servos)");
  char tmpl[] = "/tmp/bc-rehearsal-XXXXXX";
  if (::mkdtemp(tmpl) == nullptr) {
    throw std::runtime_error(std::string("rehearsal: cannot make a port folder: ") +
                             std::strerror(errno));
  }
  dir_ = tmpl;
  link_ = dir_ + "/ttyUSB0";
  for (const WireFault& f : options_.faults) faults_.push_back({f, false});
  {
    std::lock_guard lock(mutex_);
    OpenPtyLocked();
  }
  thread_ = std::thread([this] { Run(); });
}

SimBoard::~SimBoard() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  thread_.join();
  std::lock_guard lock(mutex_);
  ClosePtyLocked();
  std::error_code ec;
  std::filesystem::remove_all(dir_, ec);
}

void SimBoard::OpenPtyLocked() {
  termios tio{};
  ::cfmakeraw(&tio);
  char name[256] = {};
  if (::openpty(&master_, &slave_, name, &tio, nullptr) != 0) {
    throw std::runtime_error(std::string("rehearsal: openpty failed: ") + std::strerror(errno));
  }
  ::tcsetattr(master_, TCSANOW, &tio);
  ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
  ::fcntl(master_, F_SETFD, FD_CLOEXEC);
  ::fcntl(slave_, F_SETFD, FD_CLOEXEC);
  // The stable name moves to the new device in one rename, as udev's does.
  const std::string tmp = link_ + ".new";
  std::error_code ec;
  std::filesystem::remove(tmp, ec);
  std::filesystem::create_symlink(name, tmp, ec);
  if (!ec) std::filesystem::rename(tmp, link_, ec);
  if (ec) throw std::runtime_error("rehearsal: cannot name the port: " + ec.message());
}

void SimBoard::ClosePtyLocked() {
  if (master_ >= 0) ::close(master_);
  if (slave_ >= 0) ::close(slave_);
  master_ = slave_ = -1;
}

void SimBoard::Attach(sim::SimArm* servos) { servos_ = servos; }

int SimBoard::JointOn(long ch) const {
  for (int j = 0; j < kJointCount; ++j) {
    if (options_.servos.Channel(j) == ch) return j;
  }
  return -1;
}

double SimBoard::PositionLocked(int ch, Clock::time_point t) const {
  const Channel& c = channels_[static_cast<std::size_t>(ch)];
  if (c.duration_ms <= 0) return c.target;
  const double ms = std::chrono::duration<double, std::milli>(t - c.t0).count();
  return c.start + (c.target - c.start) * std::clamp(ms / c.duration_ms, 0.0, 1.0);
}

int SimBoard::Pulse(int ch) const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(std::lround(PositionLocked(ch & 31, Clock::now())));
}

std::vector<std::string> SimBoard::Lines() const {
  std::lock_guard lock(mutex_);
  return lines_;
}

std::vector<std::string> SimBoard::Events() const {
  std::lock_guard lock(mutex_);
  return events_;
}

double SimBoard::SecondsArmed() const {
  std::lock_guard lock(mutex_);
  if (!armed_) return -1.0;
  return std::chrono::duration<double>(Clock::now() - armed_at_).count();
}

bool SimBoard::Away() const {
  std::lock_guard lock(mutex_);
  return unplugged_ || rebooting_;
}

void SimBoard::LogLocked(Clock::time_point t, const std::string& what) {
  char buf[32];
  std::snprintf(buf, sizeof buf,
                "%.2f s: ", armed_ ? std::chrono::duration<double>(t - armed_at_).count() : 0.0);
  events_.push_back(buf + what);
}

void SimBoard::ApplyFaultsLocked(Clock::time_point now) {
  if (unplugged_ && now >= away_until_) {
    OpenPtyLocked();
    unplugged_ = false;
    in_wire_ = out_wire_ = now;
    LogLocked(now, "the USB adapter is back");
  }
  if (rebooting_ && now >= away_until_) {
    rebooting_ = false;
    LogLocked(now, "the board answers again, every channel off");
  }
  if (!armed_) return;
  const double s = std::chrono::duration<double>(now - armed_at_).count();
  for (Pending& p : faults_) {
    if (p.started || s < p.fault.at_s) continue;
    p.started = true;
    const auto away =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(p.fault.for_s));
    switch (p.fault.kind) {
      case WireFaultKind::kLostReply:
        drop_reply_ = true;
        break;
      case WireFaultKind::kGarbled:
        garble_reply_ = true;
        break;
      case WireFaultKind::kUnplug:
        if (unplugged_) break;
        ClosePtyLocked();
        std::filesystem::remove(link_);
        inbox_.clear();
        outbox_.clear();
        unplugged_ = true;
        away_until_ = now + away;
        LogLocked(now, "the USB adapter vanished (the board keeps its pulses)");
        break;
      case WireFaultKind::kBrownOut:
        for (Channel& c : channels_) c = Channel{};
        line_.clear();
        inbox_.clear();
        outbox_.clear();
        rebooting_ = true;
        away_until_ = std::max(away_until_, now + away);
        LogLocked(now, "brown-out: the board reset, every pulse stopped (the servos go limp)");
        break;
    }
  }
}

void SimBoard::ReceiveLocked(char c, Clock::time_point t) {
  if (rebooting_) return;  // bytes that arrive while the board restarts are lost
  if (c == '\r') {
    lines_.push_back(line_);
    const std::string line = line_;
    line_.clear();
    HandleLineLocked(line, t);
  } else if (c == '\x1b') {
    line_.clear();
  } else if (line_.size() < kLineMax) {
    line_.push_back(c);
  }
}

void SimBoard::HandleLineLocked(const std::string& s, Clock::time_point t) {
  std::size_t i = 0;
  std::string reply;
  std::vector<std::pair<long, long>> moves;  // channel, pulse
  long time_ms = -1;
  while (i < s.size()) {
    const char c = s[i];
    if (c == ' ') {
      ++i;
    } else if (c == '#') {
      ++i;
      const long ch = Number(s, i);
      if (i < s.size() && s[i] == 'P') {
        ++i;
        moves.emplace_back(ch, Number(s, i));
      }
    } else if ((c == 'T' || c == 'S') && !moves.empty()) {
      ++i;
      const long v = Number(s, i);
      if (c == 'T') time_ms = v;
    } else if (s.compare(i, 3, "VER") == 0) {
      i += 3;
      reply += std::string(kBoardVersion) + "\r";
    } else if (s.compare(i, 2, "SS") == 0) {
      i += 2;
      reply += "\"\"\r";
    } else if (c == 'R' && i + 1 < s.size() && std::isdigit(static_cast<unsigned char>(s[i + 1]))) {
      ++i;
      const long r = Number(s, i);
      reply += std::to_string(registers_[static_cast<std::size_t>(r) & 255]) + "\r";
    } else if (s.compare(i, 4, "STOP") == 0) {
      i += 4;
      StopChannelLocked(Number(s, i), t);
    } else if (s.compare(i, 2, "QP") == 0) {
      i += 2;
      const long ch = Number(s, i);
      const double pos = ch >= 0 && ch < 32 ? PositionLocked(static_cast<int>(ch), t) : 0.0;
      reply.push_back(static_cast<char>(static_cast<unsigned char>(pos / 10.0)));
    } else if (c == 'Q') {
      ++i;
      bool moving = false;
      for (int ch = 0; ch < 32; ++ch)
        moving |=
            std::abs(PositionLocked(ch, t) - channels_[static_cast<std::size_t>(ch)].target) > 0.5;
      reply += moving ? "+" : ".";
    } else {
      ++i;  // the board ignores what it does not understand
    }
  }
  if (!moves.empty()) MoveLocked(moves, time_ms, t);
  if (!reply.empty()) ReplyLocked(std::move(reply), s, t);
}

void SimBoard::MoveLocked(const std::vector<std::pair<long, long>>& moves, long time_ms,
                          Clock::time_point t) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Joints jumped, timed;
  jumped.fill(nan);
  timed.fill(nan);
  bool any_jump = false, any_timed = false;
  for (auto [ch, pw] : moves) {
    if (ch < 0 || ch >= 32 || pw < 0) continue;
    Channel& c = channels_[static_cast<std::size_t>(ch)];
    const double here = PositionLocked(static_cast<int>(ch), t);
    const bool is_timed = time_ms > 0 && here != 0 && pw != 0;
    c.start = here;
    c.target = pw == 0 ? 0
                       : std::clamp<double>(static_cast<double>(pw), ssc32::kBoardMinPulseUs,
                                            ssc32::kBoardMaxPulseUs);
    c.t0 = t;
    c.duration_ms = is_timed ? static_cast<double>(time_ms) : 0.0;
    if (is_timed && !armed_) {
      armed_ = true;
      armed_at_ = t;
    }
    const int j = JointOn(ch);
    if (j < 0 || pw == 0) continue;  // no servo there, or its pulse stopped (the horn goes limp)
    const double angle = options_.servos.PulseToAngle(j, c.target);
    (is_timed ? timed : jumped)[j] = angle;
    (is_timed ? any_timed : any_jump) = true;
  }
  std::lock_guard world(world_mutex_);
  if (servos_ == nullptr) return;
  if (any_jump) servos_->Write(jumped, 0);
  if (any_timed) servos_->Write(timed, static_cast<int>(time_ms));
}

void SimBoard::StopChannelLocked(long ch, Clock::time_point t) {
  if (ch < 0 || ch >= 32) return;
  Channel& c = channels_[static_cast<std::size_t>(ch)];
  c.target = c.start = PositionLocked(static_cast<int>(ch), t);
  c.duration_ms = 0;
  const int j = JointOn(ch);
  if (j < 0 || c.target == 0) return;
  Joints hold;
  hold.fill(std::numeric_limits<double>::quiet_NaN());
  hold[j] = options_.servos.PulseToAngle(j, c.target);
  std::lock_guard world(world_mutex_);
  if (servos_ != nullptr) servos_->Write(hold, 0);
}

void SimBoard::ReplyLocked(std::string bytes, const std::string& line, Clock::time_point t) {
  if (drop_reply_) {
    drop_reply_ = false;
    LogLocked(t, "lost the reply to '" + Printable(line) + "'");
    return;
  }
  if (garble_reply_) {
    garble_reply_ = false;
    for (char& c : bytes) c = static_cast<char>(static_cast<unsigned char>(c) ^ kGarbleMask);
    LogLocked(t, "garbled the reply to '" + Printable(line) + "'");
  }
  out_wire_ = std::max(out_wire_, t + options_.reply_latency);
  for (char c : bytes) {
    out_wire_ += byte_time_;
    outbox_.emplace_back(out_wire_, c);
  }
}

void SimBoard::Run() {
  char buf[256];
  for (;;) {
    int fd = -1;
    Clock::time_point next;
    {
      std::lock_guard lock(mutex_);
      if (stop_) return;
      const Clock::time_point now = Clock::now();
      ApplyFaultsLocked(now);
      while (!inbox_.empty() && inbox_.front().first <= now) {
        const auto [t, c] = inbox_.front();
        inbox_.pop_front();
        ReceiveLocked(c, t);
      }
      while (master_ >= 0 && !outbox_.empty() && outbox_.front().first <= now) {
        const char c = outbox_.front().second;
        if (::write(master_, &c, 1) != 1 && errno == EAGAIN) break;  // the driver reads later
        outbox_.pop_front();
      }
      next = now + std::chrono::milliseconds(5);
      if (!inbox_.empty()) next = std::min(next, inbox_.front().first);
      if (!outbox_.empty()) next = std::min(next, outbox_.front().first);
      if (unplugged_ || rebooting_) next = std::min(next, away_until_);
      fd = master_;
    }
    const auto wait = std::max<Clock::duration>(Clock::duration::zero(), next - Clock::now());
    if (fd < 0) {
      std::this_thread::sleep_for(wait);
      continue;
    }
    pollfd p{fd, POLLIN, 0};
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(wait).count();
    const timespec ts{static_cast<time_t>(ns / 1'000'000'000),
                      static_cast<long>(ns % 1'000'000'000)};
    if (::ppoll(&p, 1, &ts, nullptr) <= 0 || !(p.revents & POLLIN)) continue;
    std::lock_guard lock(mutex_);
    if (fd != master_) continue;  // unplugged meanwhile
    const ssize_t n = ::read(master_, buf, sizeof buf);
    const Clock::time_point now = Clock::now();
    for (ssize_t k = 0; k < n; ++k) {
      // Each byte is received when its stop bit is: one byte time after the
      // previous one, or after it was sent.
      in_wire_ = std::max(in_wire_, now) + byte_time_;
      inbox_.emplace_back(in_wire_, buf[k]);
    }
  }
}

}  // namespace bc::rehearsal
