#include "reports/table1.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

namespace bc::reports {
namespace {
constexpr double kZ = 1.959963984540054;  // two-sided 95%

bool Demonstrated(double offset) { return std::abs(offset) >= 1.0 - 1e-9; }

struct MeanAcc {
  double sum = 0.0;
  int n = 0;
  void Add(double v) {
    sum += v;
    ++n;
  }
  std::optional<double> Mean() const {
    return n > 0 ? std::optional<double>(sum / n) : std::nullopt;
  }
};
}  // namespace

double SuccessCount::WilsonLow() const {
  if (trials == 0) return 0.0;
  const double n = trials, p = successes / n, z2 = kZ * kZ;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = kZ * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n);
  return std::max(0.0, centre - half);
}

double SuccessCount::WilsonHigh() const {
  if (trials == 0) return 1.0;
  const double n = trials, p = successes / n, z2 = kZ * kZ;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = kZ * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n);
  return std::min(1.0, centre + half);
}

int DemoCount(const ModelRecord& m) { return static_cast<int>(m.train_demo_ids.size()); }

std::vector<Table1Row> BuildTable1(const ReportData& data) {
  struct Acc {
    int models = 0;
    MeanAcc train, test;
    SuccessCount success;
  };
  std::map<int, std::array<Acc, 2>> cells;  // demo count -> [delta, position]
  std::unordered_map<std::int64_t, const ModelRecord*> by_id;
  for (const ModelRecord& m : data.models) {
    by_id[m.id] = &m;
    Acc& a = cells[DemoCount(m)][static_cast<int>(m.rep)];
    ++a.models;
    a.train.Add(m.train_mse.overall);
    a.test.Add(m.test_mse.overall);
  }
  for (const TrialInfo& t : data.trials) {
    if (!Demonstrated(t.offset) || t.outcome == TrialOutcome::kRunning) continue;
    const auto it = by_id.find(t.model_id);
    if (it == by_id.end()) continue;
    SuccessCount& s = cells[DemoCount(*it->second)][static_cast<int>(it->second->rep)].success;
    ++s.trials;
    if (t.outcome == TrialOutcome::kSuccess) ++s.successes;
  }
  std::vector<Table1Row> rows;
  for (const auto& [count, acc] : cells) {
    Table1Row row;
    row.demo_count = count;
    Table1Cell* out[2] = {&row.delta, &row.position};
    for (int r = 0; r < 2; ++r) {
      out[r]->models = acc[r].models;
      out[r]->train_mse = acc[r].train.Mean();
      out[r]->test_mse = acc[r].test.Mean();
      out[r]->success = acc[r].success;
    }
    rows.push_back(row);
  }
  return rows;
}

std::vector<GeneralisationRow> BuildGeneralisation(const ReportData& data) {
  struct Acc {
    SuccessCount success;
    MeanAcc dx;
  };
  std::unordered_map<std::int64_t, const ModelRecord*> by_id;
  for (const ModelRecord& m : data.models) by_id[m.id] = &m;
  std::map<std::pair<int, double>, std::array<Acc, 2>> cells;
  for (const TrialInfo& t : data.trials) {
    if (Demonstrated(t.offset) || t.outcome == TrialOutcome::kRunning) continue;
    const auto it = by_id.find(t.model_id);
    if (it == by_id.end()) continue;
    Acc& a = cells[{DemoCount(*it->second), t.offset}][static_cast<int>(it->second->rep)];
    ++a.success.trials;
    if (t.outcome == TrialOutcome::kSuccess) ++a.success.successes;
    if (const auto dx = data.final_centre_dx.find(t.id); dx != data.final_centre_dx.end()) {
      a.dx.Add(std::abs(dx->second));
    }
  }
  std::vector<GeneralisationRow> rows;
  for (const auto& [key, acc] : cells) {
    GeneralisationRow row;
    row.demo_count = key.first;
    row.offset = key.second;
    row.delta = {acc[0].success, acc[0].dx.Mean()};
    row.position = {acc[1].success, acc[1].dx.Mean()};
    rows.push_back(row);
  }
  return rows;
}

}  // namespace bc::reports
