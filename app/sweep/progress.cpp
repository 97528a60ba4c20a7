#include "app/sweep/progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace bc::app {
namespace {
constexpr int kApproxWindowsPerDemo = 45;  // for the ETA only
}  // namespace

double TrainUnits(const ExperimentConfig& c, int count) {
  const double steps_per_epoch = std::ceil(count * kApproxWindowsPerDemo / 32.0);
  return std::max<double>(c.min_steps, c.epochs * steps_per_epoch);
}

double TrialUnits(const ExperimentConfig& c) {
  return c.trials + static_cast<double>(c.offsets.size()) * c.gen_trials;
}

ProgressView::ProgressView(const ExperimentProgressFn& fn, const ExperimentConfig& config, int jobs)
    : fn_(fn), config_(config), jobs_(std::max(1, jobs)), t0_(std::chrono::steady_clock::now()) {}

double ProgressView::Elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

void ProgressView::Report(const std::string& phase) {
  p_.phase = phase;
  p_.bench = config_.bench.Id();
  p_.elapsed_seconds = Elapsed();
  if (fn_) fn_(p_);
  p_.message.clear();
}

void ProgressView::SetCells(const std::vector<db::ExperimentCell>& cells) {
  total_units_ = 0.0;
  done_units_ = 0.0;
  for (const db::ExperimentCell& c : cells) {
    const double units = TrainUnits(config_, c.demo_count) + TrialUnits(config_);
    total_units_ += units;
    if (c.status == db::CellStatus::kDone) done_units_ += units;
  }
  p_.cells = static_cast<int>(cells.size());
}

void ProgressView::StartCell(const db::ExperimentCell& cell) {
  p_.cell = cell.number;
  p_.demo_count = cell.demo_count;
  p_.rep = cell.rep;
  p_.seed = cell.seed;
  p_.trial = 0;
  p_.trials = static_cast<int>(TrialUnits(config_));
}

void ProgressView::Passed(double units, double seconds) {
  done_units_ += units;
  if (seconds > 0.0) {
    work_seconds_ += seconds;
    work_units_ += units;
  }
}

void ProgressView::Training(const nn::TrainProgress& tp, double so_far, double train_units) {
  p_.train = tp;
  const double frac = (tp.epoch - 1 + static_cast<double>(tp.batch) / std::max(1, tp.batches)) /
                      std::max(1, tp.epochs);
  // Until this call has finished a unit, extrapolate from this model alone.
  if (work_units_ <= 0.0 && frac > 0.02) {
    p_.eta_seconds =
        so_far / (frac * train_units) * (total_units_ - done_units_ - frac * train_units) / jobs_;
  } else {
    p_.eta_seconds = Eta(frac * train_units);
  }
  Report("train");
}

double ProgressView::Eta(double extra_done) const {
  const double units = work_units_ + extra_done;
  if (units <= 0.0) return std::nan("");
  const double rate = (work_seconds_ + 1e-9) / units;
  return rate * std::max(0.0, total_units_ - done_units_ - extra_done) / jobs_;
}

void ShowExperimentProgress(const ExperimentProgress& p, ProgressLine& line) {
  if (!p.message.empty()) {
    line.Done();
    std::printf("  %s\n", p.message.c_str());
    std::fflush(stdout);
    return;
  }
  char buf[200];
  if (p.phase == "pool") {
    std::snprintf(buf, sizeof buf, "experiment: recording the demo pool on %s...", p.bench.c_str());
  } else if (p.phase == "train") {
    const double frac =
        (p.train.epoch - 1 + static_cast<double>(p.train.batch) / std::max(1, p.train.batches)) /
        std::max(1, p.train.epochs);
    std::snprintf(buf, sizeof buf, "cell %d/%d  %2d demos %-8s train %s ep %d/%d  %s  ETA %s",
                  p.cell, p.cells, p.demo_count, std::string(ToString(p.rep)).c_str(),
                  Bar(frac, 12).c_str(), p.train.epoch, p.train.epochs,
                  Duration(p.elapsed_seconds).c_str(), Duration(p.eta_seconds).c_str());
  } else if (p.phase == "trials") {
    std::snprintf(buf, sizeof buf, "cell %d/%d  %2d demos %-8s trial %d/%d  %s  ETA %s", p.cell,
                  p.cells, p.demo_count, std::string(ToString(p.rep)).c_str(), p.trial, p.trials,
                  Duration(p.elapsed_seconds).c_str(), Duration(p.eta_seconds).c_str());
  } else {
    return;
  }
  line.Update(buf);
}

}  // namespace bc::app
