#pragma once
// Which simulated bench a command runs on (`--bench`), stored with every
// demo and trial it records; trials default to the bench of the model's
// training demos, so a policy is tried where it was taught.
#include <string>

#include "db/store.hpp"
#include "drivers/sim/bench.hpp"
#include "engine/records.hpp"

namespace bc::app {

/// Stores the bench's JSON under its id (refused when the store holds other
/// values for that id) and returns the id to put on a record.
std::string RecordBench(db::Store& store, const sim::Bench& bench);

/// The bench `model`'s training demos ran on: the stored bench when they
/// name one; the randomised scenes for demos that name none (simulated
/// before benches were stored, or hardware). CliError when they ran on
/// different benches.
sim::Bench BenchOfModel(const db::Store& store, const ModelRecord& model);

}  // namespace bc::app
