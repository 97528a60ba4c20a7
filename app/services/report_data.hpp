#pragma once
// What a report shows, read from the store: one experiment's counted models
// and trials (one model per cell), or everything in the store.
#include <cstdint>
#include <optional>
#include <vector>

#include "db/store.hpp"
#include "reports/table1.hpp"

namespace bc::app {

/// Models, trials and (sim) final centring errors of one experiment, or of
/// the whole store when `experiment_id` is empty. Either way one model per
/// cell (demo count, representation, seed): an experiment's cell models; in
/// the whole store the newest model of each cell that nothing supersedes.
reports::ReportData LoadReportData(const db::Store& store,
                                   std::optional<std::int64_t> experiment_id);

/// What a report covers without --experiment: the newest experiment (a
/// sweep or the console's work), or the whole store when it holds none.
std::optional<std::int64_t> DefaultReportScope(const db::Store& store);

/// Trials of one experiment to report: per (model, seed, placement) the
/// newest scored one; a trial left aborted or e-stopped by an interrupted run
/// and then redone is superseded, one never redone is kept (and reported as
/// not counted); running ones are left out.
std::vector<TrialInfo> CountedTrials(const std::vector<TrialInfo>& trials);

}  // namespace bc::app
