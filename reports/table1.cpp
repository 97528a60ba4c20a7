#include "reports/table1.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <tuple>
#include <unordered_map>

#include "engine/behaviour.hpp"
#include "engine/trial_rules.hpp"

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

void SuccessCount::Add(TrialOutcome o) {
  switch (o) {
    case TrialOutcome::kSuccess:
      ++successes;
      ++trials;
      break;
    case TrialOutcome::kFailure:
      ++trials;
      break;
    case TrialOutcome::kAborted:
      ++aborted;
      break;
    case TrialOutcome::kEstopped:
      ++estopped;
      break;
    case TrialOutcome::kRunning:
      break;
  }
}

std::string SuccessCount::Excluded() const {
  std::string out;
  if (aborted > 0) out = std::to_string(aborted) + " aborted";
  if (estopped > 0) out += (out.empty() ? "" : ", ") + std::to_string(estopped) + " e-stopped";
  return out;
}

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

Spread SpreadOf(const std::vector<double>& values) {
  Spread s;
  s.n = static_cast<int>(values.size());
  if (values.empty()) return s;
  double sum = 0.0;
  for (double v : values) sum += v;
  const double mean = sum / s.n;
  s.mean = mean;
  s.min = *std::min_element(values.begin(), values.end());
  s.max = *std::max_element(values.begin(), values.end());
  if (s.n >= 2) {
    double sq = 0.0;
    for (double v : values) sq += (v - mean) * (v - mean);
    s.sd = std::sqrt(sq / (s.n - 1));
  }
  return s;
}

std::vector<SeedRow> BuildSeedSummary(const ReportData& data) {
  std::unordered_map<std::int64_t, SuccessCount> per_model;
  for (const TrialInfo& t : data.trials) {
    if (Demonstrated(t.offset)) per_model[t.model_id].Add(t.outcome);
  }
  struct Acc {
    std::vector<double> train, test, rate;
    int improving = 0;
    SuccessCount pooled;
    std::vector<std::pair<int, int>> kn;
  };
  std::map<int, std::array<Acc, 2>> cells;
  for (const ModelRecord& m : data.models) {
    Acc& a = cells[DemoCount(m)][static_cast<int>(m.rep)];
    a.train.push_back(m.train_mse.overall);
    a.test.push_back(m.test_mse.overall);
    a.improving += StillImproving(m) ? 1 : 0;
    const SuccessCount& k = per_model[m.id];
    if (k.trials > 0) a.rate.push_back(static_cast<double>(k.successes) / k.trials);
    a.pooled.successes += k.successes;
    a.pooled.trials += k.trials;
    a.pooled.aborted += k.aborted;
    a.pooled.estopped += k.estopped;
    a.kn.emplace_back(k.successes, k.trials);
  }
  std::vector<SeedRow> rows;
  for (const auto& [count, acc] : cells) {
    SeedRow row;
    row.demo_count = count;
    SeedCell* out[2] = {&row.delta, &row.position};
    for (int r = 0; r < 2; ++r) {
      *out[r] = {static_cast<int>(acc[r].train.size()),
                 SpreadOf(acc[r].train),
                 SpreadOf(acc[r].test),
                 SpreadOf(acc[r].rate),
                 acc[r].improving,
                 acc[r].pooled,
                 std::nullopt,
                 std::nullopt};
      if (const auto ci = RunsAndTrialsInterval(acc[r].kn, acc[r].pooled)) {
        out[r]->low = ci->low;
        out[r]->high = ci->high;
      }
    }
    rows.push_back(row);
  }
  return rows;
}

const PaperRow* PaperRowFor(int demo_count) {
  for (const PaperRow& r : kPaperTable1) {
    if (r.demo_count == demo_count) return &r;
  }
  return nullptr;
}

double FisherExactP(int k1, int n1, int k2, int n2) {
  const int k = k1 + k2, n = n1 + n2;
  const auto log_choose = [](int a, int b) {
    return std::lgamma(a + 1.0) - std::lgamma(b + 1.0) - std::lgamma(a - b + 1.0);
  };
  // P(first sample has x successes | margins): hypergeometric.
  const auto prob = [&](int x) {
    return std::exp(log_choose(n1, x) + log_choose(n2, k - x) - log_choose(n, k));
  };
  const double observed = prob(k1);
  double p = 0.0;
  for (int x = std::max(0, k - n2); x <= std::min(k, n1); ++x) {
    const double px = prob(x);
    if (px <= observed * (1.0 + 1e-7)) p += px;  // as likely as the observed table or less
  }
  return std::min(1.0, p);
}

std::optional<double> PaperP(const SuccessCount& measured, int paper_successes, int paper_trials) {
  if (measured.trials == 0 || paper_trials == 0) return std::nullopt;
  return FisherExactP(measured.successes, measured.trials, paper_successes, paper_trials);
}

std::optional<double> SmallestRejectedDifference(const SuccessCount& measured, int paper_trials) {
  if (measured.trials == 0 || paper_trials == 0) return std::nullopt;
  const double here = static_cast<double>(measured.successes) / measured.trials;
  std::optional<double> smallest;
  for (int k = 0; k <= paper_trials; ++k) {
    if (FisherExactP(measured.successes, measured.trials, k, paper_trials) >= 0.05) continue;
    const double d = std::abs(static_cast<double>(k) / paper_trials - here);
    if (!smallest || d < *smallest) smallest = d;
  }
  return smallest;
}

std::optional<RateInterval> RunsAndTrialsInterval(const std::vector<std::pair<int, int>>& per_model,
                                                  const SuccessCount& pooled) {
  const auto ci = ClusterBootstrap(per_model);
  if (!ci || pooled.trials == 0) return std::nullopt;
  return RateInterval{std::min(ci->low, pooled.WilsonLow()),
                      std::max(ci->high, pooled.WilsonHigh())};
}

int DemoCount(const ModelRecord& m) { return static_cast<int>(m.train_demo_ids.size()); }

std::vector<Table1Row> BuildTable1(const ReportData& data) {
  struct Acc {
    int models = 0;
    MeanAcc train, test;
    SuccessCount success;
    std::map<std::int64_t, SuccessCount> per_model;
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
    if (!Demonstrated(t.offset)) continue;
    const auto it = by_id.find(t.model_id);
    if (it == by_id.end()) continue;
    Acc& a = cells[DemoCount(*it->second)][static_cast<int>(it->second->rep)];
    a.success.Add(t.outcome);
    a.per_model[t.model_id].Add(t.outcome);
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
      std::vector<std::pair<int, int>> kn;
      for (const auto& [id, k] : acc[r].per_model) kn.emplace_back(k.successes, k.trials);
      if (const auto ci = RunsAndTrialsInterval(kn, acc[r].success)) {
        out[r]->low = ci->low;
        out[r]->high = ci->high;
      }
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
    a.success.Add(t.outcome);
    if (!IsScored(t.outcome)) continue;  // a stopped trial's final pose says nothing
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

std::vector<BehaviourRow> BuildBehaviour(const ReportData& data) {
  struct Ends {
    MeanAcc left, right;
  };
  struct Acc {
    int trials = 0, centred = 0;
    MeanAcc time, path, step, overshoots, between, near;
  };
  std::unordered_map<std::int64_t, const ModelRecord*> by_id;
  std::unordered_map<std::int64_t, Ends> ends;  // per model
  for (const ModelRecord& m : data.models) {
    by_id[m.id] = &m;
    Ends& e = ends[m.id];
    for (const std::int64_t d : m.train_demo_ids) {
      const auto it = data.demo_ends.find(d);
      if (it == data.demo_ends.end() || !Demonstrated(it->second.offset)) continue;
      (it->second.offset < 0 ? e.left : e.right).Add(it->second.final_base_rad);
    }
  }
  // Key: demo count, then placement (NaN sorts badly: demonstrated is -2).
  std::map<std::pair<int, double>, std::array<Acc, 2>> cells;
  for (const TrialInfo& t : data.trials) {
    if (!IsScored(t.outcome) || !t.behaviour) continue;
    const auto it = by_id.find(t.model_id);
    if (it == by_id.end()) continue;
    const bool demonstrated = Demonstrated(t.offset);
    Acc& a = cells[{DemoCount(*it->second), demonstrated ? -2.0 : t.offset}]
                  [static_cast<int>(it->second->rep)];
    const BehaviourMetrics& b = *t.behaviour;
    ++a.trials;
    if (b.time_to_centre_s) {
      ++a.centred;
      a.time.Add(*b.time_to_centre_s);
    }
    a.path.Add(b.base_path_rad);
    a.step.Add(b.max_base_step_rad);
    a.overshoots.Add(b.base_overshoots);
    const Ends& e = ends[t.model_id];
    const auto l = e.left.Mean(), r = e.right.Mean();
    if (demonstrated || !l || !r) continue;
    if (const auto f = BetweenDemonstrated(b.final_base_rad, *l, *r)) {
      a.between.Add(*f);
      a.near.Add(std::min(std::abs(*f), std::abs(*f - 1.0)) <= kNearDemonstrated ? 1.0 : 0.0);
    }
  }
  std::vector<BehaviourRow> rows;
  for (const auto& [key, acc] : cells) {
    BehaviourRow row;
    row.demo_count = key.first;
    if (key.second > -1.5) row.offset = key.second;
    BehaviourCell* out[2] = {&row.delta, &row.position};
    for (int r = 0; r < 2; ++r) {
      const Acc& a = acc[r];
      *out[r] = {a.trials,      a.centred,           a.time.Mean(),    a.path.Mean(),
                 a.step.Mean(), a.overshoots.Mean(), a.between.Mean(), a.near.Mean()};
    }
    rows.push_back(row);
  }
  return rows;
}

namespace {
std::optional<double> Median(std::vector<double> v) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : (v[h - 1] + v[h]) / 2.0;
}
}  // namespace

std::vector<ReasonRow> BuildReasons(const ReportData& data) {
  struct Acc {
    ReasonCell cell;
    std::vector<double> dx, dy, settle;
  };
  std::unordered_map<std::int64_t, const ModelRecord*> by_id;
  for (const ModelRecord& m : data.models) by_id[m.id] = &m;
  std::map<std::tuple<int, int, double>, Acc> cells;
  for (const TrialInfo& t : data.trials) {
    if (!IsScored(t.outcome) || !Demonstrated(t.offset)) continue;
    const auto it = by_id.find(t.model_id);
    if (it == by_id.end()) continue;
    Acc& a = cells[{DemoCount(*it->second), static_cast<int>(it->second->rep),
                    t.offset < 0 ? -1.0 : 1.0}];
    ReasonCell& c = a.cell;
    c.success.Add(t.outcome);
    switch (t.reason) {
      case FailureReason::kNotCentred:
        ++c.not_centred;
        break;
      case FailureReason::kNotSettled:
        ++c.not_settled;
        break;
      case FailureReason::kNoClosure:
        ++c.no_closure;
        break;
      case FailureReason::kRepeatedClosure:
        ++c.repeated;
        break;
      case FailureReason::kFault:
        ++c.fault;
        break;
      case FailureReason::kEarlyClosure:
        ++c.early_closure;
        break;
      default:
        break;
    }
    if (!t.judgement) continue;
    ++c.measured;
    if (t.judgement->dx_px) a.dx.push_back(*t.judgement->dx_px);
    if (t.judgement->dy_px) a.dy.push_back(*t.judgement->dy_px);
    if (t.judgement->settle_step_rad) {
      a.settle.push_back(*t.judgement->settle_step_rad);
      const bool moved = *t.judgement->settle_step_rad > 0.0;
      if (moved && t.judgement->settle_joint == 0) ++c.base_largest;
    }
  }
  std::vector<ReasonRow> out;
  for (auto& [key, a] : cells) {
    a.cell.median_dx_px = Median(a.dx);
    a.cell.median_dy_px = Median(a.dy);
    a.cell.median_settle_rad = Median(a.settle);
    if (!a.settle.empty())
      a.cell.max_settle_rad = *std::max_element(a.settle.begin(), a.settle.end());
    out.push_back(
        {std::get<0>(key), static_cast<ActionRep>(std::get<1>(key)), std::get<2>(key), a.cell});
  }
  return out;
}

std::vector<SuccessRule> RulesOf(const ReportData& data) {
  std::vector<SuccessRule> out;
  for (const TrialInfo& t : data.trials) {
    if (t.rule && std::find(out.begin(), out.end(), *t.rule) == out.end()) out.push_back(*t.rule);
  }
  return out;
}

std::vector<TrialOutcome> RescoreOverGrid(const TrialInfo& t, const std::vector<TrialStep>& steps) {
  constexpr std::size_t kSettles = std::size(kSensitivitySettleRad) + 1;
  std::vector<TrialOutcome> out;
  out.reserve(std::size(kSensitivityCentrePx) * kSettles);
  const bool ran = t.reason != FailureReason::kFault;
  for (const double centre : kSensitivityCentrePx) {
    for (std::size_t k = 0; k < kSettles; ++k) {
      SuccessRule rule = t.rule.value_or(SuccessRule{});
      rule.centre_tolerance_px = centre;
      rule.settle_step_rad = k < std::size(kSensitivitySettleRad)
                                 ? kSensitivitySettleRad[k]
                                 : std::numeric_limits<double>::infinity();
      // A fault stays a failure; an abort or stop stays uncounted.
      out.push_back(!IsScored(t.outcome) ? t.outcome
                    : ran                ? ScoreTrial(steps, TrialEnd::kRan, rule).outcome
                                         : TrialOutcome::kFailure);
    }
  }
  return out;
}

std::vector<RuleRow> BuildRuleSensitivity(const ReportData& data) {
  std::unordered_map<std::int64_t, const ModelRecord*> by_id;
  for (const ModelRecord& m : data.models) by_id[m.id] = &m;
  constexpr std::size_t kSettles = std::size(kSensitivitySettleRad) + 1;
  std::map<std::tuple<int, int, double>, std::vector<SuccessCount>> cells;
  for (const TrialInfo& t : data.trials) {
    if (!IsScored(t.outcome) || !Demonstrated(t.offset)) continue;
    const auto model = by_id.find(t.model_id);
    const auto outcomes = data.rescored.find(t.id);
    if (model == by_id.end() || outcomes == data.rescored.end()) continue;
    for (std::size_t c = 0; c < std::size(kSensitivityCentrePx); ++c) {
      auto& counts = cells[{DemoCount(*model->second), static_cast<int>(model->second->rep),
                            kSensitivityCentrePx[c]}];
      counts.resize(kSettles);
      for (std::size_t k = 0; k < kSettles; ++k) {
        counts[k].Add(outcomes->second.at(c * kSettles + k));
      }
    }
  }
  std::vector<RuleRow> out;
  for (auto& [key, counts] : cells) {
    out.push_back({std::get<0>(key), static_cast<ActionRep>(std::get<1>(key)), std::get<2>(key),
                   std::move(counts)});
  }
  return out;
}

std::optional<RateInterval> ClusterBootstrap(const std::vector<std::pair<int, int>>& per_model) {
  std::vector<std::pair<int, int>> models;
  for (const auto& kn : per_model) {
    if (kn.second > 0) models.push_back(kn);
  }
  if (models.empty()) return std::nullopt;
  // splitmix64: a fixed, portable sequence (std:: distributions are not).
  std::uint64_t state = 0x5eed5eed5eed5eedULL;
  const auto next = [&state] {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  const auto uniform = [&next] { return static_cast<double>(next() >> 11) * 0x1.0p-53; };
  std::vector<double> rates;
  rates.reserve(kBootstrapReplicates);
  const std::size_t m = models.size();
  for (int b = 0; b < kBootstrapReplicates; ++b) {
    long k = 0, n = 0;
    for (std::size_t s = 0; s < m; ++s) {
      const auto& [ks, ns] = models[next() % m];
      const double p = static_cast<double>(ks) / ns;
      for (int t = 0; t < ns; ++t) k += uniform() < p ? 1 : 0;
      n += ns;
    }
    rates.push_back(static_cast<double>(k) / static_cast<double>(n));
  }
  std::sort(rates.begin(), rates.end());
  const auto at = [&rates](double q) {
    const auto i = static_cast<std::size_t>(q * static_cast<double>(rates.size() - 1) + 0.5);
    return rates[std::min(i, rates.size() - 1)];
  };
  return RateInterval{at(0.025), at(0.975)};
}

}  // namespace bc::reports
