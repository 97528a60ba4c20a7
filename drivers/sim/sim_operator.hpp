#pragma once
// Who drives the simulator's demos: the human-like operator (expert_teleop.hpp,
// the default) or the earlier scripted expert (scripted_teleop.hpp), the two
// arms of the operator ablation. A stored demo names its operator in its
// notes, which Describe() writes.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/sim/sim_world.hpp"
#include "engine/records.hpp"
#include "engine/teleop.hpp"

namespace bc::sim {

enum class SimOperator { kHumanLike, kScripted };

/// "human-like" or "scripted".
const char* SimOperatorName(SimOperator op);
std::optional<SimOperator> ParseSimOperator(const std::string& name);
/// `world` must outlive the operator.
std::unique_ptr<Teleop> MakeSimOperator(SimOperator op, const SimWorld& world, std::uint64_t seed);
/// The operator name a demo recorded by `op` stores ("expert-sim", as ever,
/// for the human-like one; "scripted-sim").
const char* SimOperatorDemoName(SimOperator op);
/// Which simulated operator recorded a stored demo, from its notes: the
/// human-like operator's "sim operator (...)", the scripted expert's "sim
/// scripted expert (...)" or, from stores before the human-like operator,
/// "sim expert (...)". Nullopt for any other demo.
std::optional<SimOperator> SimOperatorOfDemo(const DemoInfo& demo);
/// One line of the habits `op` drew for these demo seeds (each parameter's
/// range over them, and how many had each occasional habit), for the card:
/// "human-like operator (drivers/sim/expert_teleop.hpp), 80 demos: reaction
/// 1..3 ticks, ...".
std::string SummariseOperators(SimOperator op, const std::vector<std::uint64_t>& seeds);

}  // namespace bc::sim
