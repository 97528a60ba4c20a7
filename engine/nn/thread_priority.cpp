#include "engine/nn/thread_priority.hpp"

#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace bc::nn {

namespace {
/// setpriority's "process" is a thread id on Linux (nice is per thread).
id_t ThisThreadId() { return static_cast<id_t>(::syscall(SYS_gettid)); }
}  // namespace

std::string ThisThreadScheduling() {
  const int policy = ::sched_getscheduler(0);
  if (policy == SCHED_FIFO || policy == SCHED_RR) {
    sched_param p{};
    ::sched_getparam(0, &p);
    return std::string(policy == SCHED_FIFO ? "SCHED_FIFO" : "SCHED_RR") + " priority " +
           std::to_string(p.sched_priority);
  }
  errno = 0;
  const int nice = ::getpriority(PRIO_PROCESS, ThisThreadId());
  const char* name = policy == SCHED_BATCH  ? "SCHED_BATCH"
                     : policy == SCHED_IDLE ? "SCHED_IDLE"
                                            : "SCHED_OTHER";
  return std::string(name) + " nice " + std::to_string(errno == 0 ? nice : 0);
}

std::string LowerThisThreadForTraining() {
  std::string refused;
  const sched_param zero{};
  if (::sched_setscheduler(0, SCHED_BATCH, &zero) != 0) {
    refused += std::string("; SCHED_BATCH refused: ") + std::strerror(errno);
  }
  if (::setpriority(PRIO_PROCESS, ThisThreadId(), 19) != 0) {
    refused += std::string("; nice 19 refused: ") + std::strerror(errno);
  }
  return ThisThreadScheduling() + refused;
}

}  // namespace bc::nn
