// Records checked against what can be derived again (db/record_check.hpp).
#include "db/record_check.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "db/schema.hpp"
#include "db/store.hpp"
#include "engine/behaviour.hpp"
#include "engine/nn/metrics.hpp"
#include "engine/nn/network.hpp"
#include "engine/trial_rules.hpp"

namespace bc::db {
namespace {

/// How the trial's loop ended, as its stored outcome says.
TrialEnd EndOf(const TrialInfo& t) {
  if (t.outcome == TrialOutcome::kAborted) return TrialEnd::kAborted;
  if (t.outcome == TrialOutcome::kEstopped) return TrialEnd::kEstopped;
  if (t.outcome == TrialOutcome::kFailure && t.reason == FailureReason::kFault) {
    return TrialEnd::kFault;
  }
  return TrialEnd::kRan;
}

std::string Outcome(TrialOutcome o, FailureReason r) {
  std::string s(ToString(o));
  if (r != FailureReason::kNone) s += " (" + std::string(ToString(r)) + ")";
  return s;
}

bool Near(double a, double b, double rel) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::abs(a - b) <= rel * std::max(std::abs(a), std::abs(b));
}

bool SameMetrics(const BehaviourMetrics& a, const BehaviourMetrics& b) {
  constexpr double kRel = 1e-9;  // the same doubles give the same sums
  const bool centre = a.time_to_centre_s.has_value() == b.time_to_centre_s.has_value() &&
                      (!a.time_to_centre_s || Near(*a.time_to_centre_s, *b.time_to_centre_s, kRel));
  return centre && Near(a.base_path_rad, b.base_path_rad, kRel) &&
         Near(a.max_base_step_rad, b.max_base_step_rad, kRel) &&
         a.base_overshoots == b.base_overshoots && Near(a.final_base_rad, b.final_base_rad, kRel);
}

std::string Num(double v) {
  std::ostringstream o;
  o.precision(9);
  o << v;
  return o.str();
}

/// The station's schema: every migration run on an empty in-memory database.
std::vector<std::string> MasterRows(sqlite3* db) {
  sqlite3_stmt* st = nullptr;
  std::vector<std::string> rows;
  if (sqlite3_prepare_v2(db,
                         "SELECT type, name, tbl_name, ifnull(sql, '') FROM sqlite_master"
                         " ORDER BY type, name",
                         -1, &st, nullptr) != SQLITE_OK) {
    throw std::runtime_error(sqlite3_errmsg(db));
  }
  while (sqlite3_step(st) == SQLITE_ROW) {
    std::string row;
    for (int c = 0; c < 4; ++c) {
      const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(st, c));
      row += std::string(text != nullptr ? text : "") + '\x1f';
    }
    rows.push_back(row);
  }
  sqlite3_finalize(st);
  return rows;
}

const std::vector<std::string>& StationSchema() {
  static const std::vector<std::string> rows = [] {
    sqlite3* db = nullptr;
    sqlite3_open(":memory:", &db);
    for (int v = 1; v <= kSchemaVersion; ++v) {
      if (sqlite3_exec(db, MigrationSql(v), nullptr, nullptr, nullptr) != SQLITE_OK) {
        const std::string why = sqlite3_errmsg(db);
        sqlite3_close(db);
        throw std::logic_error("migration " + std::to_string(v) + ": " + why);
      }
    }
    std::vector<std::string> out = MasterRows(db);
    sqlite3_close(db);
    return out;
  }();
  return rows;
}

/// "index models_one_per_cell" from a sqlite_master row.
std::string ObjectName(const std::string& row) {
  const std::size_t a = row.find('\x1f');
  const std::size_t b = row.find('\x1f', a + 1);
  return row.substr(0, a) + " " + row.substr(a + 1, b - a - 1);
}

}  // namespace

std::string Ordinal(int n) {
  const int tens = n % 100;
  const char* suffix = "th";
  if (tens < 11 || tens > 13) {
    if (n % 10 == 1) suffix = "st";
    if (n % 10 == 2) suffix = "nd";
    if (n % 10 == 3) suffix = "rd";
  }
  return std::to_string(n) + suffix;
}

std::optional<std::string> RescoreProblem(const TrialInfo& t, const std::vector<TrialStep>& steps) {
  if (t.outcome == TrialOutcome::kRunning) return std::nullopt;
  TrialScore score;
  if (EndOf(t) != TrialEnd::kRan) {
    // Stopped or faulted: judged on what ended it, whoever would have scored it.
    score = ScoreTrialByOperator(steps, false, EndOf(t));
  } else if (t.scorer == "auto") {
    if (!t.rule) return std::string("scored automatically, but its rule is not stored");
    score = ScoreTrial(steps, EndOf(t), *t.rule);
  } else if (t.scorer == "operator") {
    // The operator judged "settled"; the closures are still counted.
    score = ScoreTrialByOperator(steps, t.outcome == TrialOutcome::kSuccess, EndOf(t));
  } else {
    return "scored by '" + t.scorer + "', which is neither auto nor operator";
  }
  // A store before schema 8 called both rejections early_closure; its
  // migration split those its steps could (all, unless a step was lost).
  const bool legacy =
      t.reason == FailureReason::kEarlyClosure &&
      (score.reason == FailureReason::kNotCentred || score.reason == FailureReason::kNotSettled);
  if (score.outcome != t.outcome || (score.reason != t.reason && !legacy)) {
    return "stored " + Outcome(t.outcome, t.reason) + ", its steps score " +
           Outcome(score.outcome, score.reason);
  }
  if (score.closures != t.closures) {
    return "stored " + std::to_string(t.closures.size()) + " closures, its steps make " +
           std::to_string(score.closures.size()) +
           (score.closures.size() == t.closures.size() ? " at other steps" : "");
  }
  if (t.judgement && score.judgement != t.judgement) {
    return "its stored closure measurements are not those its steps give";
  }
  if (t.behaviour) {
    const std::optional<BehaviourMetrics> measured = MeasureBehaviour(steps);
    if (!measured || !SameMetrics(*measured, *t.behaviour)) {
      return "its stored behaviour metrics are not those of its steps";
    }
  }
  return std::nullopt;
}

std::vector<std::string> SchemaDifferences(Connection& db) {
  const std::vector<std::string>& want = StationSchema();
  const std::vector<std::string> have = MasterRows(db.handle());
  std::map<std::string, std::string> want_by, have_by;
  for (const std::string& r : want) want_by[ObjectName(r)] = r;
  for (const std::string& r : have) have_by[ObjectName(r)] = r;
  std::vector<std::string> out;
  for (const auto& [name, row] : want_by) {
    const auto h = have_by.find(name);
    if (h == have_by.end()) {
      out.push_back(name + " is missing");
    } else if (h->second != row) {
      out.push_back(name + " is not defined as the station defines it");
    }
  }
  for (const auto& [name, row] : have_by) {
    if (want_by.count(name) == 0) out.push_back(name + " is not the station's");
  }
  return out;
}

std::set<std::int64_t> Store::VerifyExperiment(const ExperimentRecord& e,
                                               const std::set<int>* only_cells,
                                               const ExperimentRules* rules, const Store* frames,
                                               const ProblemFn& problem) const {
  std::set<std::int64_t> verified;  // trials looked at
  const std::vector<ExperimentCell> cells = ListExperimentCells(e.id);
  const std::vector<TrialInfo> trials = ListTrials(e.id);
  std::optional<std::vector<DemoInfo>> pool_rows;
  if (frames != nullptr) pool_rows = frames->ListDemos();
  std::map<std::int64_t, nn::DemoData> loaded;  // the pool's frames, read once
  std::map<std::int64_t, int> model_cell;       // model id -> the cell naming it
  const std::string exp = "experiment " + std::to_string(e.id);

  // Models per cell as the models table says (a cell's unique index may be gone).
  std::map<std::int64_t, int> models_per_cell;
  {
    Statement st(*db_,
                 "SELECT cell_id, count(*) FROM models WHERE cell_id IN (SELECT id FROM "
                 "experiment_cells WHERE experiment_id = ?) GROUP BY cell_id");
    st.Add(e.id);
    while (st.Step()) models_per_cell[st.Int(0)] = static_cast<int>(st.Int(1));
  }

  for (const ExperimentCell& cell : cells) {
    if (only_cells != nullptr && only_cells->count(cell.number) == 0) continue;
    const std::string at = exp + " cell " + std::to_string(cell.number) + ": ";
    if (const auto n = models_per_cell.find(cell.id); n != models_per_cell.end() && n->second > 1) {
      problem(at + "holds " + std::to_string(n->second) + " models; a cell holds one");
      continue;
    }
    if (!cell.model_id) continue;
    const std::string model_name = "model " + std::to_string(*cell.model_id);
    if (const auto [it, fresh] = model_cell.emplace(*cell.model_id, cell.number); !fresh) {
      problem(at + model_name + " is cell " + std::to_string(it->second) +
              "'s model too; a cell holds one model of its own");
      continue;
    }
    std::optional<ModelRecord> found;
    try {
      found = GetModel(*cell.model_id);
    } catch (const StoreError& err) {
      problem(at + err.detail());
      continue;
    }
    const ModelRecord& m = *found;
    {
      Statement own(*db_, "SELECT cell_id IS ? FROM models WHERE id = ?");
      own.AddAll(cell.id, m.id);
      if (own.Step() && own.Int(0) == 0) {
        problem(at + model_name + " does not name the cell");
        continue;
      }
    }
    const std::string mat = at + model_name + ": ";

    // The model against its cell.
    if (m.experiment_id != e.id) {
      problem(mat + "not a model of " + exp);
      continue;
    }
    if (m.rep != cell.rep) {
      problem(mat + std::string(ToString(m.rep)) + ", the cell is " +
              std::string(ToString(cell.rep)));
      continue;
    }
    if (m.hyper.seed != cell.seed) {
      problem(mat + "seed " + std::to_string(m.hyper.seed) + ", the cell's is " +
              std::to_string(cell.seed));
      continue;
    }
    if (static_cast<int>(m.train_demo_ids.size()) != cell.demo_count) {
      problem(mat + "trained on " + std::to_string(m.train_demo_ids.size()) +
              " demos, the cell on " + std::to_string(cell.demo_count));
      continue;
    }
    std::optional<CellPlan> plan;
    if (rules != nullptr) {
      try {
        plan = rules->Plan(e, cell, pool_rows ? &*pool_rows : nullptr);
      } catch (const std::exception& err) {
        problem(at + "its plan cannot be made from the experiment's settings: " + err.what());
        continue;
      }
    }
    bool split_known = false;
    if (plan) {
      if (!(m.hyper == plan->hyper)) {
        problem(mat + "its hyper-parameters are not the experiment's");
        continue;
      }
      if (m.split_seed != plan->split_seed) {
        problem(mat + "split seed " + std::to_string(m.split_seed) + ", the experiment's is " +
                std::to_string(plan->split_seed));
        continue;
      }
      const std::pair<const char*, std::pair<const std::vector<std::int64_t>*,
                                             const std::optional<std::vector<std::int64_t>>*>>
          parts[] = {{"train", {&m.train_demo_ids, &plan->train}},
                     {"val", {&m.val_demo_ids, &plan->val}},
                     {"test", {&m.test_demo_ids, &plan->test}}};
      split_known = true;
      bool split_ok = true;
      for (const auto& [part, ids] : parts) {
        if (!*ids.second) {
          split_known = false;
          continue;
        }
        if (*ids.first != **ids.second) {
          problem(mat + "its " + part + " demos are not the ones the experiment's split gives");
          split_ok = false;
          break;
        }
      }
      if (!split_ok) continue;
    }

    // Its MSEs from its weights, on the frames it names (only for a model
    // of the plan's architecture, whose size the plan bounds).
    if (split_known && frames != nullptr) {
      std::optional<std::string> why;
      try {
        const nn::NetShape shape = nn::NetShape::From(m.hyper);
        if (static_cast<std::size_t>(nn::ParamLayout(shape).total) != m.weights.size()) {
          why = "its weights are not of its architecture's size";
        } else {
          nn::Evaluator eval(shape, m.hyper.history);
          const std::pair<const char*,
                          std::pair<const std::vector<std::int64_t>*, const MseReport*>>
              sets[] = {{"train", {&m.train_demo_ids, &m.train_mse}},
                        {"val", {&m.val_demo_ids, &m.val_mse}},
                        {"test", {&m.test_demo_ids, &m.test_mse}}};
          for (const auto& [part, set] : sets) {
            std::vector<const nn::DemoData*> demos;
            for (std::int64_t id : *set.first) {
              auto it = loaded.find(id);
              if (it == loaded.end()) {
                nn::DemoData d;
                d.id = id;
                d.offset = frames->GetDemo(id).offset;
                for (FrameRecord& f : frames->LoadFrames(id)) {
                  d.frames.push_back(f.frame);
                  d.joints.push_back(f.joints);
                }
                it = loaded.emplace(id, std::move(d)).first;
              }
              demos.push_back(&it->second);
            }
            const MseReport again = eval.Evaluate(m.weights, m.rep, m.norm, demos);
            bool same = Near(again.overall, set.second->overall, kMseRelTolerance);
            for (int j = 0; j < kJointCount; ++j) {
              same = same && Near(again.per_joint[j], set.second->per_joint[j], kMseRelTolerance);
            }
            if (!same) {
              why = std::string("stored ") + part + " MSE " + Num(set.second->overall) +
                    ", its weights give " + Num(again.overall) + " on the same frames";
              break;
            }
          }
        }
      } catch (const StoreError&) {
        throw;
      } catch (const std::exception& err) {
        why = std::string("its MSEs cannot be recomputed: ") + err.what();
      }
      if (why) {
        problem(mat + *why);
        continue;
      }
    }

    // Its trials: each re-scored, each of a planned scene, one scored per scene.
    std::map<std::pair<double, std::uint64_t>, std::int64_t> scored;  // scene -> trial
    int k = 0;
    for (const TrialInfo& t : trials) {
      if (t.model_id != m.id) continue;
      verified.insert(t.id);
      const std::string tat = at + "trial " + std::to_string(t.id) + " (" + model_name + "'s " +
                              Ordinal(++k) + " trial): ";
      std::optional<std::string> why;
      std::vector<TrialStep> steps;
      try {
        steps = LoadTrialSteps(t.id);
      } catch (const StoreError& err) {
        why = err.detail();
      }
      if (!why) why = RescoreProblem(t, steps);
      if (!why && plan) {
        const auto scene = std::find_if(
            plan->trials.begin(), plan->trials.end(),
            [&](const PlannedTrial& p) { return p.offset == t.offset && p.seed == t.seed; });
        if (scene == plan->trials.end()) {
          why = "at " + t.placement + " with seed " + std::to_string(t.seed) +
                ", not one of the cell's planned scenes";
        } else if (t.placement != PlacementLabel(t.offset)) {
          why = "placement '" + t.placement + "' is not its offset's";
        } else if (t.bench != plan->bench && !t.bench.empty()) {  // empty: stored before benches
          why = "on bench '" + t.bench + "', the experiment's is " + plan->bench;
        } else if (t.driver != plan->driver || t.scorer != "auto") {
          why = "run by '" + t.driver + "' and scored by '" + t.scorer +
                "', the experiment's trials are " + plan->driver + " and scored automatically";
        } else if (EndOf(t) == TrialEnd::kRan && t.step_count != plan->steps) {
          why = std::to_string(t.step_count) + " steps, a trial that ran to its end has " +
                std::to_string(plan->steps);
        } else if (IsScored(t.outcome)) {
          const auto [it, fresh] = scored.emplace(std::make_pair(t.offset, t.seed), t.id);
          if (!fresh) {
            why = "scores the scene of trial " + std::to_string(it->second) + " a second time";
          }
        }
      }
      if (why) problem(tat + *why);
    }
    if (plan && cell.status == CellStatus::kDone) {
      for (const PlannedTrial& p : plan->trials) {
        if (scored.count({p.offset, p.seed}) == 0) {
          problem(mat + "no scored trial at " + PlacementLabel(p.offset) + " with seed " +
                  std::to_string(p.seed) + ", one of the " + std::to_string(plan->trials.size()) +
                  " scenes the experiment plans");
          break;
        }
      }
    }
  }
  return verified;
}

}  // namespace bc::db
