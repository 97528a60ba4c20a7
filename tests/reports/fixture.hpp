#pragma once
// The small fixed experiment the report golden files are made from.
#include "reports/table1.hpp"

namespace bc::reports::testing {

// A small fixed experiment: demo counts 2 and 4, both representations, one
// model each (two seeds for delta@4), trials at the demonstrated placements
// and at two intermediate offsets.
inline ReportData ReportFixture() {
  ReportData d;
  d.title = "experiment 1 (fixture)";
  std::int64_t next_model = 1;
  auto model = [&](ActionRep rep, int demos, double train, double test) {
    ModelRecord m;
    m.id = next_model++;
    m.rep = rep;
    for (int i = 0; i < demos; ++i) m.train_demo_ids.push_back(100 + i);
    // Two models of one cell differ in their seed (0, 1, ...), as a sweep stores them.
    for (const ModelRecord& o : d.models) {
      if (o.rep == rep && o.train_demo_ids.size() == m.train_demo_ids.size()) ++m.hyper.seed;
    }
    m.train_mse.overall = train;
    m.test_mse.overall = test;
    d.models.push_back(m);
    return m.id;
  };
  const auto d2 = model(ActionRep::kDelta, 2, 5.16e-3, 6.22e-3);
  const auto p2 = model(ActionRep::kPosition, 2, 17.13e-3, 157.48e-3);
  const auto d4a = model(ActionRep::kDelta, 4, 5.20e-3, 6.10e-3);
  const auto d4b = model(ActionRep::kDelta, 4, 5.26e-3, 6.20e-3);
  const auto p4 = model(ActionRep::kPosition, 4, 13.23e-3, 189.08e-3);
  std::int64_t next_trial = 1;
  auto trial = [&](std::int64_t model_id, double offset, bool success, FailureReason why,
                   std::vector<int> closure_steps, double dx) {
    TrialInfo t;
    t.id = next_trial++;
    t.model_id = model_id;
    t.offset = offset;
    t.placement = PlacementLabel(offset);
    t.outcome = success ? TrialOutcome::kSuccess : TrialOutcome::kFailure;
    t.reason = why;
    t.scorer = "auto";
    t.rule = SuccessRule{};
    t.seed = 1000 + t.id;
    for (int s : closure_steps) t.closures.push_back({s, s * 100});
    if (!closure_steps.empty()) {  // measured at the first closure
      const double settle = why == FailureReason::kNotSettled ? 0.06 : 0.01;
      t.judgement = ClosureJudgement{
          dx, 0.5, 1.0, settle, why == FailureReason::kNotSettled ? 0 : 1, SettleOn::kHorns};
    }
    d.trials.push_back(t);
    d.final_centre_dx[t.id] = dx;
  };
  for (double off : {-1.0, 1.0}) {
    trial(d2, off, false, FailureReason::kNoClosure, {}, 20.0);
    trial(p2, off, false, FailureReason::kNotCentred, {12}, -15.5);
    trial(d4a, off, true, FailureReason::kNone, {55}, 0.5);
    trial(d4b, off, true, FailureReason::kNone, {61}, -1.0);
    trial(p4, off, false, FailureReason::kRepeatedClosure, {40, 70}, 3.0);
  }
  for (double off : {-0.5, 0.5}) {
    trial(d4a, off, true, FailureReason::kNone, {50}, 1.5);
    trial(p4, off, false, FailureReason::kNotSettled, {30}, 14.0);
  }
  return d;
}

/// The fixture with a training curve of `epochs` epochs on every model and
/// behaviour metrics on every trial (for the figures).
inline ReportData FixtureWithCurves(int epochs = 4) {
  ReportData d = ReportFixture();
  for (TrialInfo& t : d.trials) {
    BehaviourMetrics b;
    b.base_overshoots = static_cast<int>(t.id % 3);
    b.max_base_step_rad = 0.01 * static_cast<double>(t.id);
    b.base_path_rad = 0.1 * static_cast<double>(t.id);
    t.behaviour = b;
  }
  for (ModelRecord& m : d.models) {
    for (int e = 1; e <= epochs; ++e) {
      const double k = static_cast<double>(m.id);
      m.curve.push_back({e, 0.8 / (e * (1.0 + 0.1 * k)), (2.0 + k) * 1e-3 / e, 0.5 * e});
    }
  }
  return d;
}

}  // namespace bc::reports::testing
