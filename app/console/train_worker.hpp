#pragma once
// Background training for the console: trains a plan of models one after
// another on its own thread and db::Store; progress is copied out under a
// lock. A model is stored only when its training finished (TrainAndStore
// inserts at the end), so cancelling keeps nothing half-written.
#include <atomic>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "app/console/snapshot.hpp"

namespace bc::app::console {

/// Public members are thread-safe. Not copyable.
class TrainWorker {
 public:
  static constexpr int kLossHistory = 120;  ///< batch losses kept for the sparkline

  explicit TrainWorker(std::string db_path) : db_path_(std::move(db_path)) {}
  ~TrainWorker();
  TrainWorker(const TrainWorker&) = delete;
  TrainWorker& operator=(const TrainWorker&) = delete;

  /// False while a plan is running.
  bool Start(std::vector<TrainRequest> plan);
  void Cancel() { cancel_ = true; }
  TrainState State() const;
  /// Bumped whenever a model is stored.
  std::uint64_t store_version() const;
  /// Cancels and joins.
  void Shutdown();

 private:
  void Run(std::vector<TrainRequest> plan);

  std::string db_path_;
  mutable std::mutex mutex_;  // guards state_, version_
  TrainState state_;
  std::uint64_t version_ = 0;
  std::atomic<bool> cancel_{false};
  std::thread thread_;
};

}  // namespace bc::app::console
