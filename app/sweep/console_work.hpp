#pragma once
// The experiment the console's work forms. The operator trains models and
// runs trials by hand; they still make one experiment, so every table,
// figure and the card count it as they count a sweep: one model per cell
// (demo count, representation, seed), a retrain superseding the cell's
// earlier model (Store::InsertCellModel), and only the cell models' trials.
// Nothing plans, resumes or re-derives it: its settings are what the
// operator chose, stored with each model.
#include <cstdint>
#include <optional>
#include <string>

#include "db/store.hpp"
#include "engine/records.hpp"

namespace bc::app {

/// The stored settings of console work: {"kind":"console","driver":...}.
/// Its models train on the driver's demos (of any bench; each trial runs on
/// its model's bench, BenchOfModel).
std::string ConsoleWorkJson(const std::string& driver);

/// True when `e` is console work (ConsoleWorkJson), not a sweep.
bool IsConsoleWork(const ExperimentRecord& e);
/// The driver of console work; empty for any other experiment.
std::string ConsoleWorkDriver(const ExperimentRecord& e);

/// The console work with `driver` ("sim", "ssc32"): the store's newest
/// such experiment, else a new one, "console work", running.
std::int64_t ConsoleExperiment(db::Store& store, const std::string& driver);

/// The console experiment `model` belongs to, if it belongs to one: its
/// trials join that experiment.
std::optional<std::int64_t> ConsoleExperimentOf(const db::Store& store, const ModelRecord& model);

}  // namespace bc::app
