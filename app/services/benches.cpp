#include "app/services/benches.hpp"

#include <charconv>
#include <nlohmann/json.hpp>
#include <set>

#include "app/common/error.hpp"

namespace bc::app {

std::string RecordBench(db::Store& store, const sim::Bench& bench) {
  store.RecordBench(bench.Id(), nlohmann::json(bench).dump());
  return bench.Id();
}

sim::Bench BenchOfModel(const db::Store& store, const ModelRecord& model) {
  // Demos that name no bench (hardware, or simulated before benches were
  // stored) ran on no fixed bench: in the simulator, the randomised scenes.
  const std::string randomised = sim::Bench::Randomised().Id();
  std::set<std::string> ids;
  for (const std::int64_t id : model.train_demo_ids) {
    const std::string bench = store.GetDemo(id).bench;
    ids.insert(bench.empty() ? randomised : bench);
  }
  if (ids.size() > 1) {
    std::string names;
    for (const std::string& id : ids) names += (names.empty() ? "" : ", ") + id;
    throw CliError("model " + std::to_string(model.id) + "'s demos ran on different benches (" +
                   names + "); choose one with --bench");
  }
  if (ids.empty() || *ids.begin() == randomised) return sim::Bench::Randomised();
  const auto json = store.BenchJson(*ids.begin());
  if (!json) throw CliError("bench " + *ids.begin() + " is named by demos but not stored");
  try {
    return nlohmann::json::parse(*json).get<sim::Bench>();
  } catch (const std::exception& e) {
    throw CliError("bench " + *ids.begin() + ": stored JSON unreadable: " + e.what());
  }
}

}  // namespace bc::app
