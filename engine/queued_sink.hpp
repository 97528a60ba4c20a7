#pragma once
// Sinks that keep the 10 Hz loop off the store's write lock: the loop hands
// each frame (or step) to a writer thread through a bounded queue and
// returns at once; the writer thread makes the inner sink's calls (a
// DemoWriter's commit, which may wait up to the store's busy timeout on
// another process's lock). Used for wall-clock recording and trials.
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "engine/records.hpp"
#include "engine/sinks.hpp"
#include "engine/status.hpp"

namespace bc {

/// Frames a queue holds by default: 12.8 s at 10 Hz, far past any lock a
/// store keeps in normal use, and about 3.5 MB of frames.
inline constexpr int kWriteQueueCapacity = 128;

/// A bounded single-producer queue drained by its own writer thread. All
/// `capacity` slots are allocated at construction, so Push does not allocate
/// (beyond a fault's text). Push is called from one thread (the loop's); the
/// writer thread alone calls `write`. Not copyable.
///
/// Guarantees: every record pushed is written, in order, before Drain
/// returns or the destructor ends, even after a write failed (the inner
/// sink refuses what it cannot take, e.g. after a store fault). The first
/// failed write is kept: every later Push returns it, so the loop stops the
/// arm within one tick of it.
template <typename Record>
class WriteQueue {
 public:
  WriteQueue(int capacity, std::function<Status(const Record&)> write)
      : slots_(static_cast<std::size_t>(capacity < 1 ? 1 : capacity)),
        write_(std::move(write)),
        thread_([this] { Run(); }) {}
  ~WriteQueue() { Drain(); }
  WriteQueue(const WriteQueue&) = delete;
  WriteQueue& operator=(const WriteQueue&) = delete;

  /// Copies `r` into the queue and returns at once, without waiting on the
  /// writer. Refused (StatusCode::kStore) when the queue is full, the
  /// queue is drained, or an earlier write failed (that write's fault).
  Status Push(const Record& r) {
    std::size_t slot = 0;
    {
      std::lock_guard lock(mutex_);
      if (!fault_.ok()) return fault_;
      if (closed_) return Status::Fault(StatusCode::kStore, "the writer was already drained");
      if (count_ == slots_.size()) {
        return Status::Fault(
            StatusCode::kStore,
            "the store fell behind: " + std::to_string(count_) + " records waiting to be written");
      }
      slot = (head_ + count_) % slots_.size();
    }
    // The writer reads only slots already counted in: this one is ours.
    slots_[slot] = r;
    {
      std::lock_guard lock(mutex_);
      ++count_;
      if (count_ > deepest_) deepest_ = count_;
    }
    ready_.notify_one();
    return Status::Ok();
  }

  /// Waits until every pushed record is written and stops the writer
  /// thread. Returns the first failed write's fault, or ok. Idempotent.
  Status Drain() {
    {
      std::lock_guard lock(mutex_);
      closed_ = true;
    }
    ready_.notify_one();
    if (thread_.joinable()) thread_.join();
    std::lock_guard lock(mutex_);
    return fault_;
  }

  /// Records the inner sink accepted so far.
  int written() const {
    std::lock_guard lock(mutex_);
    return written_;
  }
  /// The most records that waited at once (1: the writer kept up).
  int deepest() const {
    std::lock_guard lock(mutex_);
    return static_cast<int>(deepest_);
  }

 private:
  void Run() {
    std::unique_lock lock(mutex_);
    for (;;) {
      ready_.wait(lock, [this] { return count_ > 0 || closed_; });
      if (count_ == 0) return;  // closed and drained
      const std::size_t slot = head_;
      lock.unlock();
      const Status st = write_(slots_[slot]);
      lock.lock();
      head_ = (head_ + 1) % slots_.size();
      --count_;
      if (st.ok()) {
        ++written_;
      } else if (fault_.ok()) {
        fault_ = st;
      }
    }
  }

  std::vector<Record> slots_;
  std::function<Status(const Record&)> write_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::size_t head_ = 0;   // next slot to write
  std::size_t count_ = 0;  // slots pushed, not yet written
  std::size_t deepest_ = 0;
  int written_ = 0;
  bool closed_ = false;
  Status fault_;
  std::thread thread_;  // last: starts once everything above is built
};

/// A DemoSink that queues frames for `inner`, which the writer thread alone
/// calls until Finish: the inner sink (and the store connection behind a
/// DemoWriter) must not be used by anyone else meanwhile. Finish waits for
/// every frame handed over to be written, then finishes `inner` on the
/// calling thread. A frame the writer could not store cuts the demo short:
/// a demo is never marked complete over a frame that was refused. Destroyed
/// without Finish, it still writes every frame handed over.
class QueuedDemoSink final : public DemoSink {
 public:
  explicit QueuedDemoSink(DemoSink& inner, int capacity = kWriteQueueCapacity);
  /// Returns at once (see WriteQueue::Push).
  Status Append(const FrameRecord& frame) override;
  Status Finish(const DemoInfo& final_info) override;
  /// Frames `inner` accepted (complete after Finish).
  int written() const { return queue_.written(); }
  int deepest() const { return queue_.deepest(); }

 private:
  DemoSink& inner_;
  WriteQueue<FrameRecord> queue_;
};

/// TrialSink counterpart of QueuedDemoSink: a step the writer could not
/// store makes the trial a fault (kept, not counted as the model's).
class QueuedTrialSink final : public TrialSink {
 public:
  explicit QueuedTrialSink(TrialSink& inner, int capacity = kWriteQueueCapacity);
  Status AppendStep(const TrialStep& step) override;
  Status Finish(const TrialInfo& final_info) override;
  int written() const { return queue_.written(); }
  int deepest() const { return queue_.deepest(); }

 private:
  TrialSink& inner_;
  WriteQueue<TrialStep> queue_;
};

}  // namespace bc
