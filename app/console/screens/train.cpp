// The Train screen (3): the form, the training and its curves.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "app/console/screens/screen_text.hpp"

namespace bc::app::console {

namespace {
/// The fraction of the run done, 0..1.
double Done(const nn::TrainProgress& p) {
  return p.epochs > 0
             ? (p.epoch - 1 + static_cast<double>(p.batch) / std::max(1, p.batches)) / p.epochs
             : 0.0;
}
}  // namespace

std::vector<int> TrainScreen::DemoChoices(const StationSnapshot& s) {
  const int most = MaxTrainDemos(s.pool);
  std::vector<int> choices;
  for (int n : kDemoChoices) {
    if (n <= most) choices.push_back(n);
  }
  if (most > 0 && (choices.empty() || choices.back() != most)) choices.push_back(most);
  choices.push_back(0);  // the sweep
  return choices;
}

int TrainScreen::demos(const StationSnapshot& s) const {
  const std::vector<int> choices = DemoChoices(s);
  if (demos_ == 0) return 0;
  int best = choices.front();  // the largest choice not above the wanted count
  for (int n : choices) {
    if (n != 0 && n <= demos_) best = n;
  }
  return best;
}

std::vector<TrainRequest> TrainScreen::Plan(const StationSnapshot& s) const {
  const int most = MaxTrainDemos(s.pool);
  std::vector<int> counts;
  if (most == 0) return {};
  if (demos(s) == 0) {
    for (int n = 2; n <= most; n *= 2) counts.push_back(n);
    if (counts.empty()) counts.push_back(most);
  } else {
    counts.push_back(demos(s));
  }
  std::vector<ActionRep> reps;
  if (rep_ != 1) reps.push_back(ActionRep::kDelta);
  if (rep_ != 0) reps.push_back(ActionRep::kPosition);
  std::vector<TrainRequest> plan;
  for (int n : counts) {
    for (ActionRep r : reps) {
      TrainRequest q;
      q.rep = r;
      q.demos = n;
      q.epochs = kEpochChoices[epochs_];
      q.min_steps = kMinStepChoices[min_steps_];
      q.seed = static_cast<std::uint64_t>(seed_);
      q.split_seed = 0;
      plan.push_back(q);
    }
  }
  return plan;
}

std::string CancelTrainingQuestion(const StationSnapshot& s) {
  const TrainState& t = s.train;
  const nn::TrainProgress& p = t.progress;
  std::string q = "cancel training " + t.what + " at " + Fmt("%.0f%%", 100 * Done(p));
  if (p.epochs > 0)
    q += " (epoch " + std::to_string(p.epoch) + "/" + std::to_string(p.epochs) + ")";
  return q + " and lose it? y/n";
}

std::string TrainScreen::Refusal(Action action, const StationSnapshot& s) const {
  switch (action) {
    case Action::kValueUp:
    case Action::kValueDown:
    case Action::kStart:
      if (s.train.running) return "training running: c cancels";
      if (action == Action::kStart && Plan(s).empty()) {
        return "not enough complete demos (need 3+): record on screen 2";
      }
      return "";
    case Action::kCancel:
      return s.train.running ? "" : "no training running: Enter starts one";
    default:
      return "";
  }
}

KeyResult TrainScreen::HandleKey(Action action, const StationSnapshot& s,
                                 std::vector<Command>& out) {
  if (MoveField(action, field_, kFieldCount)) return KeyResult::Changed();
  if (!Refusal(action, s).empty()) return KeyResult::Unchanged();
  switch (action) {
    case Action::kValueUp:
    case Action::kValueDown:
      switch (field_) {
        case kRep:
          rep_ = Step(rep_, 3, action);
          break;
        case kDemos: {
          const std::vector<int> choices = DemoChoices(s);
          const int at = static_cast<int>(std::find(choices.begin(), choices.end(), demos(s)) -
                                          choices.begin());
          demos_ = choices[Step(at, static_cast<int>(choices.size()), action)];
          break;
        }
        case kEpochs:
          epochs_ = Step(epochs_, static_cast<int>(std::size(kEpochChoices)), action);
          break;
        case kMinSteps:
          min_steps_ = Step(min_steps_, static_cast<int>(std::size(kMinStepChoices)), action);
          break;
        case kSeed:
          seed_ = std::max(0, seed_ + (action == Action::kValueUp ? 1 : -1));
          break;
      }
      return KeyResult::Changed();
    case Action::kStart:
      out.push_back(cmd::StartTraining{Plan(s)});
      return KeyResult::Changed();
    case Action::kCancel:
      // Asked first: a cancelled run is lost (models of the plan stored so far stay).
      out.push_back(cmd::Ask{
          {Question::Kind::kCancelTraining, CancelTrainingQuestion(s), "training goes on"}});
      return KeyResult::Changed();
    default:
      return KeyResult::Unchanged();
  }
}

View TrainScreen::Draw(const StationSnapshot& s) const {
  View v;
  const int complete = CompleteDemos(s);
  const int most = MaxTrainDemos(s.pool);
  v.lines.push_back(Line("Train", Style::kHeading)
                        .Add("   " + std::to_string(complete) + " complete demos: N up to " +
                             std::to_string(most) + " (80/10/10 split)"));
  AddField(v, field_ == kRep, "representation", kRepNames[rep_]);
  std::string demos_text;
  const std::vector<TrainRequest> plan = Plan(s);
  if (most == 0) {
    demos_text = "none (need 3+ complete demos)";
  } else if (demos(s) == 0) {
    demos_text = "sweep";
    for (const TrainRequest& q : plan) {
      if (q.rep == (rep_ == 1 ? ActionRep::kPosition : ActionRep::kDelta)) {
        demos_text += " " + std::to_string(q.demos);
      }
    }
  } else {
    demos_text = std::to_string(demos(s));
  }
  AddField(v, field_ == kDemos, "demos N", demos_text);
  std::string epochs_text = std::to_string(kEpochChoices[epochs_]);
  if (!plan.empty()) {
    // The most any model of the plan runs: the trainer stops earlier once
    // the validation MSE stops improving, and runs at least min steps.
    int runs = 0;
    for (const TrainRequest& q : plan) {
      runs = std::max(runs, EpochsRun(q.epochs, q.patience, q.min_steps,
                                      StepsPerEpoch(s.pool, q.demos, q.split_seed)));
    }
    if (runs > kEpochChoices[epochs_]) {
      epochs_text += " (up to ~" + std::to_string(runs) + ": min " +
                     std::to_string(kMinStepChoices[min_steps_]) + " steps)";
    }
  }
  AddField(v, field_ == kEpochs, "epochs", epochs_text);

  AddField(v, field_ == kMinSteps, "min steps", std::to_string(kMinStepChoices[min_steps_]));
  AddField(v, field_ == kSeed, "seed", std::to_string(seed_));
  v.lines.emplace_back("");
  const TrainState& t = s.train;
  if (t.running) {
    const nn::TrainProgress& p = t.progress;
    const double done = Done(p);
    v.lines.push_back(
        Line("training ", Style::kWarn)
            .Add(t.what + "  (" + std::to_string(t.job) + "/" + std::to_string(t.jobs) + ")"));
    v.lines.emplace_back(ProgressBar(done, 30) + Fmt(" %3.0f%%", 100 * done));
    char buf[128];
    std::snprintf(buf, sizeof buf, "epoch %d/%d  batch %d/%d  loss %.4f  ETA %s", p.epoch, p.epochs,
                  p.batch, p.batches, p.loss, Seconds(p.eta_seconds).c_str());
    v.lines.emplace_back(buf);
    v.lines.push_back(Line("loss ", Style::kDim).Add(Sparkline(t.losses, 40), Style::kGood));
  } else {
    v.lines.emplace_back(Plan(s).empty() ? "not enough complete demos to train (need 3+)"
                                         : "Enter trains " + std::to_string(Plan(s).size()) +
                                               " model(s) in the background",
                         Style::kDim);
    if (!t.losses.empty()) {
      v.lines.push_back(Line("loss ", Style::kDim).Add(Sparkline(t.losses, 40), Style::kGood));
    }
  }
  if (!t.message.empty()) v.lines.emplace_back(t.message, Style::kBold);
  v.lines.emplace_back("");
  v.lines.emplace_back("models", Style::kHeading);
  const std::size_t shown = std::min<std::size_t>(s.models.size(), 6);
  for (std::size_t i = s.models.size() - shown; i < s.models.size(); ++i) {
    v.lines.emplace_back("  " + ModelLine(s.models[i]));
  }
  AddFault(v, s);
  return v;
}

}  // namespace bc::app::console
