#include "drivers/ssc32/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace bc::ssc32 {
namespace {

using Clock = std::chrono::steady_clock;

speed_t BaudConstant(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 38400:
      return B38400;
    case 115200:
      return B115200;
    default:
      return B0;
  }
}

bool Vanished(int err) { return err == EIO || err == ENXIO || err == ENODEV || err == EBADF; }

}  // namespace

bool IsSupportedBaud(int baud) { return BaudConstant(baud) != B0; }

SerialPort::SerialPort(const std::string& path, int baud) : path_(path), baud_(baud) {
  if (!IsSupportedBaud(baud)) {
    throw SerialError("serial " + path + ": baud " + std::to_string(baud) +
                      " unsupported (9600, 38400 or 115200)");
  }
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw SerialError("serial " + path + ": cannot open: " + std::strerror(errno));
  termios tio{};
  if (::tcgetattr(fd_, &tio) != 0) {
    const int err = errno;
    ::close(fd_);
    throw SerialError("serial " + path + ": not a serial port: " + std::strerror(err));
  }
  ::cfmakeraw(&tio);  // no echo, no canonical mode, no CR/NL translation, 8 bits
  tio.c_cflag &= ~static_cast<tcflag_t>(PARENB | CSTOPB | CSIZE | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;  // reads never block: poll() is the only wait
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, BaudConstant(baud));
  ::cfsetospeed(&tio, BaudConstant(baud));
  if (::tcsetattr(fd_, TCSANOW, &tio) != 0) {
    const int err = errno;
    ::close(fd_);
    throw SerialError("serial " + path + ": cannot configure: " + std::strerror(err));
  }
  ::tcflush(fd_, TCIOFLUSH);
}

SerialPort::~SerialPort() {
  if (fd_ >= 0) ::close(fd_);
}

std::chrono::milliseconds SerialPort::WireTime(std::size_t bytes) const {
  return std::chrono::milliseconds((bytes * 10 * 1000 + baud_ - 1) / baud_);
}

Status SerialPort::Wait(short events, Clock::time_point deadline, const char* what) {
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    pollfd p{fd_, events, 0};
    const int n = ::poll(&p, 1, static_cast<int>(std::max<long long>(left, 0)));
    if (n < 0) {
      if (errno == EINTR) continue;
      return Status::Fault(StatusCode::kDisconnected,
                           path_ + " vanished (poll: " + std::strerror(errno) + ")");
    }
    if (n == 0)
      return Status::Fault(StatusCode::kTimeout, std::string("no reply (") + what + " timed out)");
    if (p.revents & events) return Status::Ok();  // data first: a reply may precede a hang-up
    if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) {
      return Status::Fault(StatusCode::kDisconnected, path_ + " vanished (hang-up)");
    }
  }
}

Status SerialPort::Write(std::string_view bytes, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout + WireTime(bytes.size());
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n > 0) {
      bytes.remove_prefix(static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
      if (Vanished(errno)) {
        return Status::Fault(StatusCode::kDisconnected,
                             path_ + " vanished (write: " + std::strerror(errno) + ")");
      }
      return Status::Fault(path_ + " write failed: " + std::strerror(errno));
    }
    if (Status s = Wait(POLLOUT, deadline, "write"); !s) return s;
  }
  return Status::Ok();
}

Status SerialPort::ReadExact(std::size_t n, std::string& out, std::chrono::milliseconds timeout) {
  out.clear();
  const auto deadline = Clock::now() + timeout + WireTime(n);
  char buf[64];
  while (out.size() < n) {
    if (Status s = Wait(POLLIN, deadline, "read"); !s) {
      if (!out.empty() && s.code() == StatusCode::kTimeout) {
        return Status::Fault(StatusCode::kTimeout, "short reply (" + std::to_string(out.size()) +
                                                       " of " + std::to_string(n) + " bytes)");
      }
      return s;
    }
    const ssize_t got = ::read(fd_, buf, std::min(sizeof buf, n - out.size()));
    if (got > 0) {
      out.append(buf, static_cast<std::size_t>(got));
    } else if (got == 0) {
      return Status::Fault(StatusCode::kDisconnected, path_ + " vanished (end of file)");
    } else if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
      return Status::Fault(StatusCode::kDisconnected,
                           path_ + " vanished (read: " + std::strerror(errno) + ")");
    }
  }
  return Status::Ok();
}

Status SerialPort::ReadUntil(char terminator, std::size_t max, std::string& out,
                             std::chrono::milliseconds timeout) {
  out.clear();
  const auto deadline = Clock::now() + timeout + WireTime(max);
  while (out.size() < max) {
    if (Status s = Wait(POLLIN, deadline, "read"); !s) return s;
    char c = 0;
    const ssize_t got = ::read(fd_, &c, 1);
    if (got == 1) {
      out.push_back(c);
      if (c == terminator) return Status::Ok();
    } else if (got == 0) {
      return Status::Fault(StatusCode::kDisconnected, path_ + " vanished (end of file)");
    } else if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
      return Status::Fault(StatusCode::kDisconnected,
                           path_ + " vanished (read: " + std::strerror(errno) + ")");
    }
  }
  return Status::Fault(StatusCode::kGarbled,
                       "garbled reply (no terminator in " + std::to_string(max) + " bytes)");
}

void SerialPort::DiscardInput() {
  ::tcflush(fd_, TCIFLUSH);
  // A pty ignores part of tcflush's semantics on some kernels; drain what is there.
  char buf[256];
  while (::read(fd_, buf, sizeof buf) > 0) {
  }
}

bool SerialPort::InputPending() {
  pollfd p{fd_, POLLIN, 0};
  return ::poll(&p, 1, 0) > 0 && (p.revents & POLLIN);
}

}  // namespace bc::ssc32
