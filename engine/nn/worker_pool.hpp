#pragma once
// A fixed set of threads that run numbered tasks in lock-step with the
// caller: Run(n, f) calls f(task, worker) for task = worker, worker + W, ...
// on W workers (worker 0 is the calling thread) and returns when all are done.
// Threads start in the constructor; Run never allocates. Run is not
// re-entrant and is called from one thread. A background pool's workers run
// behind every normal thread (thread_priority.hpp), so a 10 Hz loop beside
// training keeps its ticks; the calling thread is the caller's to lower.
#include <barrier>
#include <exception>
#include <thread>
#include <utility>
#include <vector>

#include "engine/nn/thread_priority.hpp"

namespace bc::nn {

class WorkerPool {
 public:
  explicit WorkerPool(int threads, bool background = false)
      : threads_(threads < 1 ? 1 : threads), start_(threads_), done_(threads_), errors_(threads_) {
    for (int w = 1; w < threads_; ++w) {
      workers_.emplace_back([this, w, background] {
        if (background) LowerThisThreadForTraining();
        for (;;) {
          start_.arrive_and_wait();
          if (stop_) return;
          Work(w);
          done_.arrive_and_wait();
        }
      });
    }
  }
  ~WorkerPool() {
    stop_ = true;
    if (threads_ > 1) start_.arrive_and_wait();
    for (auto& t : workers_) t.join();
  }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return threads_; }

  /// Rethrows the first task exception (by worker order) after all finish.
  template <typename F>
  void Run(int tasks, F& f) {
    fn_ = [](void* ctx, int task, int worker) { (*static_cast<F*>(ctx))(task, worker); };
    ctx_ = &f;
    tasks_ = tasks;
    if (threads_ > 1) start_.arrive_and_wait();
    Work(0);
    if (threads_ > 1) done_.arrive_and_wait();
    for (auto& e : errors_) {
      if (e) std::rethrow_exception(std::exchange(e, nullptr));
    }
  }

 private:
  void Work(int worker) {
    try {
      for (int t = worker; t < tasks_; t += threads_) fn_(ctx_, t, worker);
    } catch (...) {
      errors_[worker] = std::current_exception();
    }
  }

  int threads_;
  std::barrier<> start_, done_;
  std::vector<std::exception_ptr> errors_;
  std::vector<std::thread> workers_;
  void (*fn_)(void*, int, int) = nullptr;
  void* ctx_ = nullptr;
  int tasks_ = 0;
  bool stop_ = false;  // written before the start barrier, read after it
};

}  // namespace bc::nn
