#include "app/sweep/console_work.hpp"

#include <nlohmann/json.hpp>

#include "engine/recorder.hpp"

namespace bc::app {
namespace {

struct Settings {
  std::string driver;
};

std::optional<Settings> ReadSettings(const ExperimentRecord& e) {
  const nlohmann::json j = nlohmann::json::parse(e.config_json, nullptr, false);
  if (!j.is_object() || j.value("kind", "") != "console") return std::nullopt;
  const auto text = [&j](const char* key) {
    const auto it = j.find(key);
    return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
  };
  return Settings{text("driver")};
}

}  // namespace

std::string ConsoleWorkJson(const std::string& driver) {
  return nlohmann::json{{"kind", "console"}, {"driver", driver}}.dump();
}

bool IsConsoleWork(const ExperimentRecord& e) { return ReadSettings(e).has_value(); }

std::string ConsoleWorkDriver(const ExperimentRecord& e) {
  const auto s = ReadSettings(e);
  return s ? s->driver : std::string();
}

std::int64_t ConsoleExperiment(db::Store& store, const std::string& driver) {
  const std::vector<ExperimentRecord> all = store.ListExperiments();
  for (auto e = all.rbegin(); e != all.rend(); ++e) {
    const auto s = ReadSettings(*e);
    if (s && s->driver == driver) return e->id;
  }
  ExperimentRecord record;
  record.name = "console work";
  record.config_json = ConsoleWorkJson(driver);
  record.status = "running";
  record.created_ms = UnixMsNow();
  record.notes = "formed by the console: one model per cell, a retrain supersedes";
  return store.CreateExperiment(record);
}

std::optional<std::int64_t> ConsoleExperimentOf(const db::Store& store, const ModelRecord& model) {
  if (!model.experiment_id) return std::nullopt;
  if (!IsConsoleWork(store.GetExperiment(*model.experiment_id))) return std::nullopt;
  return model.experiment_id;
}

}  // namespace bc::app
