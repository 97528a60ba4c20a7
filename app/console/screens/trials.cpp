// The Trials screen (4): a model's series of trials, live, scored and rerun.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "app/console/screens/screen_text.hpp"

namespace bc::app::console {

namespace {
/// The last trial, when it was not counted (aborted, e-stopped) and can be rerun.
const TrialInfo* Uncounted(const StationSnapshot& s) {
  if (!s.last_trial || s.last_trial->id == 0) return nullptr;
  const TrialOutcome o = s.last_trial->outcome;
  return o == TrialOutcome::kAborted || o == TrialOutcome::kEstopped ? &*s.last_trial : nullptr;
}
}  // namespace

std::string SeriesSummary(int run, const reports::SuccessCount& c) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%d trial%s: %d/%d success", run, run == 1 ? "" : "s", c.successes,
                c.trials);
  std::string out = buf;
  if (c.trials > 0) {
    std::snprintf(buf, sizeof buf, " [%.2f, %.2f]", c.WilsonLow(), c.WilsonHigh());
    out += buf;
  }
  if (const std::string left = c.Excluded(); !left.empty()) out += " (" + left + ", not counted)";
  return out;
}

std::string TrialsScreen::Refusal(Action action, const StationSnapshot& s) const {
  switch (action) {
    case Action::kValueUp:
    case Action::kValueDown:
      return s.job == RigJob::kTrial ? "trial running: a aborts" : "";
    case Action::kStart:
      if (s.awaiting_placement) return "";  // Enter: the plant is placed
      if (s.models.empty()) return "no model yet: train one on screen 3";
      if (s.awaiting_score) return "score the last trial first: y or n";
      return Busy(s);
    case Action::kCancel:
      return s.job == RigJob::kTrial ? "" : "no trial running: Enter starts one";
    case Action::kScoreSuccess:
    case Action::kScoreFailure:
      if (s.awaiting_score) return "";
      return s.sim ? "y/n scores hardware trials only" : "nothing to score: run a trial first";
    case Action::kRerun:
      if (s.awaiting_score) return "score the last trial first: y or n";
      if (!Busy(s).empty()) return Busy(s);
      if (Uncounted(s) == nullptr) {
        return s.last_trial ? "the last trial counted: Enter starts a new one"
                            : "nothing to rerun: no trial aborted or e-stopped";
      }
      return "";
    default:
      return "";
  }
}

KeyResult TrialsScreen::HandleKey(Action action, const StationSnapshot& s,
                                  std::vector<Command>& out) {
  const int models = static_cast<int>(s.models.size());
  const int model = model_ < 0 || model_ >= models ? models - 1 : model_;
  if (MoveField(action, field_, kFieldCount)) return KeyResult::Changed();
  if (!Refusal(action, s).empty()) return KeyResult::Unchanged();
  switch (action) {
    case Action::kValueUp:
    case Action::kValueDown:
      if (field_ == kModel && models > 0) model_ = Step(model, models, action);
      if (field_ == kPlacement) {
        placement_ = Step(placement_, static_cast<int>(PlacementChoices().size()), action);
      }
      if (field_ == kCount) {
        count_ = std::clamp(count_ + (action == Action::kValueUp ? 1 : -1), 1, kMaxSeries);
      }
      if (field_ == kPace) paced_ = !paced_;
      return KeyResult::Changed();
    case Action::kStart:
      if (s.awaiting_placement) {
        out.push_back(cmd::ContinueSeries{});
        return KeyResult::Changed();
      }
      if (s.job != RigJob::kIdle || models == 0 || s.awaiting_score) return KeyResult::Unchanged();
      out.push_back(cmd::StartTrial{s.models[model].id, PlacementChoices()[placement_],
                                    paced_ || !s.sim, count_, std::nullopt});
      return KeyResult::Changed();
    case Action::kRerun: {
      const TrialInfo* t = Uncounted(s);
      if (t == nullptr) return KeyResult::Unchanged();
      // The sim rebuilds the very scene from its stored seed; on hardware the
      // operator sets the placement up again.
      out.push_back(cmd::StartTrial{t->model_id, t->offset, paced_ || !s.sim, 1,
                                    s.sim ? std::optional<std::uint64_t>(t->seed) : std::nullopt});
      return KeyResult::Changed();
    }
    case Action::kCancel:
      if (s.job != RigJob::kTrial) return KeyResult::Unchanged();
      out.push_back(cmd::AbortTrial{});
      return KeyResult::Changed();
    case Action::kScoreSuccess:
    case Action::kScoreFailure:
      if (!s.awaiting_score) return KeyResult::Unchanged();
      out.push_back(cmd::Score{action == Action::kScoreSuccess});
      return KeyResult::Changed();
    default:
      return KeyResult::Unchanged();
  }
}

View TrialsScreen::Draw(const StationSnapshot& s) const {
  View v;
  v.lines.emplace_back("Trials", Style::kHeading);
  const int models = static_cast<int>(s.models.size());
  const int model = model_ < 0 || model_ >= models ? models - 1 : model_;
  if (models == 0) {
    AddField(v, field_ == kModel, "model", "none: train one (3)");
  } else {
    const ModelSummary& m = s.models[model];
    AddField(v, field_ == kModel, "model",
             std::to_string(m.id) + " " + std::string(ToString(m.rep)) +
                 " N=" + std::to_string(m.demos));
  }
  AddField(v, field_ == kPlacement, "placement", PlacementLabel(PlacementChoices()[placement_]));
  AddField(v, field_ == kPace, "pace",
           !s.sim   ? "wall clock (hardware)"
           : paced_ ? "real time"
                    : "fast (virtual clock)");
  AddField(v, field_ == kCount, "trials/Enter", std::to_string(count_));
  v.lines.emplace_back("");
  const bool series = s.series_total > 1;
  const std::string of = series ? " " + std::to_string(std::min(s.series_run + 1, s.series_total)) +
                                      "/" + std::to_string(s.series_total)
                                : "";
  if (s.awaiting_placement) {
    v.lines.push_back(
        Line("trial" + of + ": ", Style::kWarn)
            .Add("place the plant like the reference, then press Enter", Style::kBold));
    v.lines.emplace_back("a ends the series; SPC stops the arm", Style::kDim);
  } else if (s.job == RigJob::kTrial && s.ticks == 0) {
    // The job is taken but no step has run (scene, model, the arm's
    // engagement): RUNNING would claim a trial that may never start.
    v.lines.push_back(Line("STARTING" + of + " ", Style::kWarn)
                          .Add("the trial begins at its first step", Style::kDim));
  } else if (s.job == RigJob::kTrial) {
    const double left = std::max(0, s.trial_steps - s.ticks) * kTickSeconds;
    v.lines.push_back(
        Line("RUNNING" + of + " ", Style::kWarn)
            .Add(Fmt("%4.1f s left", left), Style::kBold)
            .Add("   closures ")
            .Add(std::to_string(s.closures), s.closures > 1 ? Style::kBad : Style::kBold));
  } else if (s.awaiting_score) {
    v.lines.push_back(
        Line("Trial over with exactly one closure. Settled on the plant?", Style::kWarn));
    v.lines.push_back(
        Line("y", Style::kSelected).Add(" success   ").Add("n", Style::kSelected).Add(" failure"));
  } else if (s.last_trial) {
    v.lines.push_back(Line("last  ", Style::kDim)
                          .Add(TrialLine(*s.last_trial), OutcomeStyle(s.last_trial->outcome)));
    if (const TrialInfo* t = Uncounted(s); t != nullptr) {
      const std::string why = StopDescription(*t);
      v.lines.push_back(Line("      not counted in k/n", Style::kWarn)
                            .Add(why.empty() ? "" : ": " + why, Style::kDim));
      v.lines.emplace_back(s.estopped ? "      r reruns it once R, y release the stop"
                           : s.sim    ? "      r reruns this scene (same seed)"
                                      : "      r reruns this placement",
                           Style::kDim);
    } else {
      v.lines.push_back(
          Line("      scored by ", Style::kDim).Add(s.last_trial->scorer, Style::kDim));
    }
  } else if (s.estopped) {
    v.lines.emplace_back(kEstopRefusal, Style::kBad);
  } else {
    v.lines.emplace_back(
        "Enter starts " + std::to_string(count_) + " 10.0 s trial" + (count_ == 1 ? "" : "s"),
        Style::kDim);
  }
  if (series && s.series_run > 0) {
    v.lines.push_back(Line(s.job == RigJob::kTrial ? "so far  " : "series  ", Style::kDim)
                          .Add(SeriesSummary(s.series_run, s.series), Style::kBold));
  }
  v.lines.emplace_back("");
  v.lines.emplace_back("success k/n per model", Style::kHeading);
  int listed = 0;
  for (auto it = s.models.rbegin(); it != s.models.rend() && listed < 4; ++it) {
    if (it->success.trials + it->success.aborted + it->success.estopped == 0) continue;
    v.lines.emplace_back("  " + ModelLine(*it));
    ++listed;
  }
  if (listed == 0) v.lines.emplace_back("  no trials yet", Style::kDim);
  v.lines.emplace_back("recent", Style::kHeading);
  const std::size_t shown = std::min<std::size_t>(s.recent_trials.size(), 4);
  for (std::size_t i = s.recent_trials.size() - shown; i < s.recent_trials.size(); ++i) {
    v.lines.emplace_back("  " + TrialLine(s.recent_trials[i]),
                         OutcomeStyle(s.recent_trials[i].outcome));
  }
  AddFault(v, s);
  v.images.push_back({"policy view", s.live, s.live_version});
  if (s.awaiting_placement) {
    v.images.push_back({"reference " + PlacementLabel(s.series_offset), s.trial_reference,
                        s.trial_reference_version});
  }
  return v;
}

}  // namespace bc::app::console
