#pragma once
// Fills the dataset card (reports/card.hpp) of one stored experiment.
#include <cstdint>

#include "db/store.hpp"
#include "reports/card.hpp"

namespace bc::app {

/// The card's data for experiment `id`: its config (and the command that
/// reruns it), bench, pool and the same bench's other demos, split, models
/// with weight checksums, trial counts and the report's tables. CliError for
/// an unknown experiment or a config this version cannot read.
reports::CardData LoadCardData(const db::Store& store, std::int64_t id);

}  // namespace bc::app
