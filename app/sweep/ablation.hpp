#pragma once
// The bench x operator ablation (`report --table ablation`): every sweep in
// the store is one arm, named by the bench it ran on and the simulated
// operator who recorded its pool (read from the pool's demos); the
// console's work is not a sweep.
#include <vector>

#include "db/store.hpp"
#include "reports/table1.hpp"

namespace bc::app {

/// Every sweep's Table I, oldest first; empty when the store holds none.
std::vector<reports::AblationArm> LoadAblation(const db::Store& store);

}  // namespace bc::app
