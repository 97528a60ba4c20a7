#include "app/console/train_worker.hpp"

#include <cstdio>

#include "db/store.hpp"
#include "engine/nn/thread_priority.hpp"

namespace bc::app::console {

TrainWorker::~TrainWorker() { Shutdown(); }

void TrainWorker::Shutdown() {
  cancel_ = true;
  if (thread_.joinable()) thread_.join();
}

bool TrainWorker::Start(std::vector<TrainRequest> plan) {
  std::lock_guard lock(mutex_);
  if (state_.running || plan.empty()) return false;
  if (thread_.joinable()) thread_.join();  // the last plan's thread has finished
  cancel_ = false;
  state_.running = true;
  state_.jobs = static_cast<int>(plan.size());
  state_.job = 0;
  state_.losses.clear();
  state_.message.clear();
  thread_ = std::thread([this, p = std::move(plan)]() mutable { Run(std::move(p)); });
  return true;
}

TrainState TrainWorker::State() const {
  std::lock_guard lock(mutex_);
  return state_;
}

std::uint64_t TrainWorker::store_version() const {
  std::lock_guard lock(mutex_);
  return version_;
}

void TrainWorker::Run(std::vector<TrainRequest> plan) {
  // The operator records and runs trials while this trains: this thread and
  // the trainer's workers run behind the rig's loop (issue 22).
  nn::LowerThisThreadForTraining();
  for (TrainRequest& q : plan) q.background = true;
  std::string message;
  int stored = 0;
  try {
    db::Store store(db_path_);
    for (std::size_t i = 0; i < plan.size() && !cancel_; ++i) {
      const TrainRequest& q = plan[i];
      {
        std::lock_guard lock(mutex_);
        state_.job = static_cast<int>(i) + 1;
        state_.what = std::string(ToString(q.rep)) + " N=" + std::to_string(q.demos);
        state_.progress = {};
      }
      const TrainedModel m = TrainAndStore(
          store, q,
          [this](const nn::TrainProgress& p) {
            std::lock_guard lock(mutex_);
            state_.progress = p;
            state_.losses.push_back(p.loss);
            while (state_.losses.size() > kLossHistory) state_.losses.pop_front();
          },
          &cancel_);
      ++stored;
      char buf[160];
      std::snprintf(buf, sizeof buf, "model %lld stored: %s, test MSE %.2fe-3",
                    static_cast<long long>(m.id), state_.what.c_str(),
                    m.record.test_mse.overall * 1e3);
      message = buf;
      std::lock_guard lock(mutex_);
      ++version_;
      state_.message = message;
    }
    if (cancel_) message = "cancelled; " + std::to_string(stored) + " finished model(s) kept";
  } catch (const nn::TrainingCancelled&) {
    message = "cancelled; " + std::to_string(stored) + " finished model(s) kept, none half-written";
  } catch (const std::exception& e) {
    message = std::string("training failed: ") + e.what();
  }
  std::lock_guard lock(mutex_);
  state_.running = false;
  state_.message = message;
}

}  // namespace bc::app::console
