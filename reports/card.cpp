#include "reports/card.hpp"

#include <cstdio>
#include <map>
#include <sstream>
#include <string>

#include "reports/escape.hpp"
#include "reports/format.hpp"

namespace bc::reports {
namespace {

std::string Fixed1(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

std::string Mse3(double rad2) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", rad2 * 1e3);
  return buf;
}

/// A Markdown table cell: stored text never breaks the table or the page.
std::string Cell(const std::string& s) { return MarkdownText(s); }

/// Placement x status counts as a Markdown table, statuses as columns.
void CountTable(std::ostringstream& o, const std::vector<CardDemoCount>& counts) {
  std::map<std::string, std::map<std::string, int>> by;
  std::map<std::string, int> statuses;
  for (const CardDemoCount& c : counts) {
    by[c.placement][c.status] += c.count;
    statuses[c.status] += c.count;
  }
  o << "| placement |";
  for (const auto& [s, n] : statuses) o << " " << Cell(s) << " |";
  o << "\n|---|";
  for (std::size_t i = 0; i < statuses.size(); ++i) o << "---:|";
  o << "\n";
  for (const auto& [placement, row] : by) {
    o << "| " << Cell(placement) << " |";
    for (const auto& [s, n] : statuses) {
      const auto it = row.find(s);
      o << " " << (it == row.end() ? 0 : it->second) << " |";
    }
    o << "\n";
  }
}

}  // namespace

std::string RenderCard(const CardData& c) {
  std::ostringstream o;
  o << "# Dataset card: experiment " << c.experiment_id;
  if (!c.name.empty()) o << " (" << Cell(c.name) << ")";
  o << "\n\n";
  o << (c.console ? "Behaviour-cloning work of the delta-vs-position experiment done by hand at "
                    "the bcstation console: models trained and trials run by the operator, "
                    "counted one model per cell (demo count, representation, seed). Status: "
                  : "A behaviour-cloning sweep of the delta-vs-position experiment recorded and "
                    "run by bcstation. Status: ")
    << Cell(c.status);
  if (!c.created_utc.empty()) o << "; started " << c.created_utc;
  if (!c.finished_utc.empty()) o << ", finished " << c.finished_utc;
  o << ".\n\n";

  o << "## How to reproduce\n\n```\n" << c.reproduce << "\n```\n\n";
  if (c.console) {
    o << "Each model stores its settings, split and demos, and each trial its scene seed, so "
         "each can be rerun alone (`bcstation train`, `bcstation trial`); the whole was chosen "
         "by hand.\n\n";
  } else if (c.pool_imported) {
    o << "The pool holds imported demos (see Demos), which no command records: the command "
         "rebuilds this experiment only in a store that holds the same imported demos.\n\n";
  } else {
    o << "Every seed is in the command: the pool's demos, the split, the models' initialisation "
         "and batch order, and the trial scenes are all drawn from them, so the command rebuilds "
         "the same experiment in an empty store.\n\n";
  }

  o << "## Software\n\n- card written by bcstation " << Cell(c.software) << "\n";
  o << "- models trained by:";
  for (const std::string& v : c.model_code_versions) o << " `" << v << "`";
  o << "\n\n";

  o << "## Bench and calibration\n\n- bench:";
  for (const std::string& b : c.benches) o << " `" << b << "`";
  o << "\n- calibration: " << Cell(c.calibration) << "\n";
  if (!c.bench_json.empty()) {
    o << "\n<details><summary>the bench's values</summary>\n\n```json\n"
      << c.bench_json << "\n```\n</details>\n";
  }
  o << "\n";

  o << "## Demos\n\nThe pool: " << c.pool
    << (c.console ? " demos, the ones its models were split from.\n\n"
                  : " demos, every one complete (an experiment records until it has "
                    "enough).\n\n");
  CountTable(o, c.pool_counts);
  if (!c.pool_sources.empty()) {
    o << "\nWhere they came from:\n\n";
    for (const std::string& line : c.pool_sources) o << "- " << Cell(line) << "\n";
  }
  if (!c.operators.empty()) {
    o << "\nWho recorded them (each habit's range over these demos, drawn from the demo's "
         "seed):\n\n";
    for (const std::string& line : c.operators) o << "- " << Cell(line) << "\n";
  }
  if (!c.other_counts.empty()) {
    o << "\nRecorded on the same bench but not in the pool (discarded, cut short, or beyond "
         "what the pool needed):\n\n";
    CountTable(o, c.other_counts);
  }
  if (!c.exclusions.empty()) {
    o << "\nExcluded by the operator (kept in the store; no model trained after its exclusion "
         "uses it, no new pool or export takes it):\n\n";
    for (const std::string& line : c.exclusions) o << "- " << Cell(line) << "\n";
  }
  o << "\n## Split\n\n80/10/10 by demo, seed " << c.split_seed << ": " << c.split_train
    << " train, " << c.split_val << " validation, " << c.split_test
    << " test. A model of N demos trains on N of the training demos (a nested draw), is "
       "selected on the validation demos and reported on the test demos.\n\n";

  const HyperParams& h = c.hyper;
  o << "## Hyper-parameters\n\n";
  if (c.console) o << "Of the model trained on the most demos; each model stores its own.\n\n";
  o << ""
    << "| history H | conv channels | feature | LSTM hidden | learning rate | batch | most epochs "
       "| "
       "patience | min Adam steps |\n|---:|---|---:|---:|---:|---:|---:|---:|---:|\n"
    << "| " << h.history << " | " << h.conv1 << ", " << h.conv2 << ", " << h.conv3 << ", "
    << h.conv4 << " | " << h.feature << " | " << h.hidden << " | " << h.lr << " | " << h.batch
    << " | " << h.epochs << " | " << (h.patience > 0 ? std::to_string(h.patience) : "-") << " | "
    << (c.min_steps >= 0 ? std::to_string(c.min_steps) : "-") << " |\n\n";
  if (h.patience > 0) {
    o << "Each model trains until its validation MSE has not improved by 0.5% in " << h.patience
      << " epochs (at least that many, and at least the min Adam steps; at most the most "
         "epochs), and keeps the epoch with the lowest validation MSE.\n\n";
  }

  o << "## Models\n\nMSE x1e-3 (rad^2); weights checksum XXH64 over the float32 weights.\n\n"
    << "| id | rep | demos | seed | best epoch / run | train MSE | val MSE | test MSE | weights "
       "XXH64 | code |\n|---:|---|---:|---:|---:|---:|---:|---:|---|---|\n";
  int improving = 0;
  for (const CardModel& m : c.models) {
    improving += m.still_improving ? 1 : 0;
    o << "| " << m.id << " | " << ToString(m.rep) << " | " << m.demos << " | " << m.seed << " | "
      << m.best_epoch << "/" << m.epochs << (m.still_improving ? " still improving" : "") << " | "
      << Mse3(m.train_mse) << " | " << Mse3(m.val_mse) << " | " << Mse3(m.test_mse) << " | `"
      << m.weights_xxh64 << "` | `" << m.code_version << "` |\n";
  }

  if (improving > 0) {
    o << "\n"
      << improving << " model" << (improving == 1 ? "" : "s")
      << " stopped at the budget with the best epoch the last (still improving): more epochs "
         "might have lowered the validation MSE.\n";
  }

  if (!c.superseded.empty()) {
    o << "\nSuperseded by a retrain in their cell (kept, never counted; their "
      << c.superseded_trials << " trials are not in the counts below):\n\n";
    for (const std::string& line : c.superseded) o << "- " << Cell(line) << "\n";
  }

  const CardTrials& t = c.trials;
  o << "\n## Trials\n\n"
    << t.total << " trials: " << t.success << " success, " << t.failure << " failure (these "
    << t.success + t.failure << " are counted in k/n: " << t.demonstrated
    << " at the demonstrated placements, " << t.intermediate << " between them), " << t.aborted
    << " aborted and " << t.estopped
    << (c.console ? " e-stopped (not counted), "
                  : " e-stopped (not counted; rerun by the experiment), ")
    << t.running << " left running.\n\n";

  o << "## Success rule\n\n";
  if (c.trial_steps > 0) {
    o << "A trial is " << c.trial_steps << " ticks at 10 Hz (" << Fixed1(c.trial_steps / 10.0)
      << " s). Every command is clamped to the joint limits and to at most ";
    for (int j = 0; j < kJointCount; ++j) {
      o << (j == 0                 ? ""
            : j + 1 == kJointCount ? " and "
                                   : ", ")
        << c.max_step[j] << " (" << kJointNames[j] << ")";
    }
    o << " rad of change a tick. ";
  }
  if (c.rules.empty()) {
    o << "The operator judged whether the arm had settled on the plant; the closures were "
         "counted automatically.\n\n";
  } else {
    o << "A trial succeeds with exactly one gripper closure, made while " << RulesText(c.rules)
      << ".\n\n";
  }

  o << "## Results\n\n" << c.results_markdown << "\n";
  o << "Figures: `bcstation report --experiment " << c.experiment_id
    << " --figure mse|success|behaviour|curves --format pgfplots|svg|png -o FILE`.\n";
  return o.str();
}

}  // namespace bc::reports
