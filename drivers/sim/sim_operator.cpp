#include "drivers/sim/sim_operator.hpp"

#include <algorithm>
#include <cstdio>

#include "drivers/sim/expert_teleop.hpp"
#include "drivers/sim/scripted_teleop.hpp"

namespace bc::sim {

const char* SimOperatorName(SimOperator op) {
  return op == SimOperator::kScripted ? "scripted" : "human-like";
}

std::optional<SimOperator> ParseSimOperator(const std::string& name) {
  if (name == "human-like") return SimOperator::kHumanLike;
  if (name == "scripted") return SimOperator::kScripted;
  return std::nullopt;
}

std::unique_ptr<Teleop> MakeSimOperator(SimOperator op, const SimWorld& world, std::uint64_t seed) {
  if (op == SimOperator::kScripted) return std::make_unique<ScriptedTeleop>(world, seed);
  return std::make_unique<ExpertTeleop>(world, seed);
}

const char* SimOperatorDemoName(SimOperator op) {
  return op == SimOperator::kScripted ? "scripted-sim" : "expert-sim";
}

std::optional<SimOperator> SimOperatorOfDemo(const DemoInfo& demo) {
  if (demo.driver != "sim") return std::nullopt;
  if (demo.notes.starts_with("sim operator (")) return SimOperator::kHumanLike;
  if (demo.notes.starts_with("sim scripted expert (") || demo.notes.starts_with("sim expert (")) {
    return SimOperator::kScripted;
  }
  return std::nullopt;
}

namespace {

/// "lo..hi" of one habit over the styles, to `digits` decimals ("2" when lo == hi).
template <typename S, typename T>
std::string Range(const std::vector<S>& styles, T S::*habit, int digits) {
  double lo = static_cast<double>(styles.front().*habit), hi = lo;
  for (const S& s : styles) {
    lo = std::min(lo, static_cast<double>(s.*habit));
    hi = std::max(hi, static_cast<double>(s.*habit));
  }
  char buf[64];
  if (lo == hi) {
    std::snprintf(buf, sizeof buf, "%.*f", digits, lo);
  } else {
    std::snprintf(buf, sizeof buf, "%.*f..%.*f", digits, lo, digits, hi);
  }
  return buf;
}

std::string Fixed1(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

template <typename S>
std::vector<S> Styles(const std::vector<std::uint64_t>& seeds) {
  std::vector<S> out;
  for (const std::uint64_t seed : seeds) out.push_back(S::FromSeed(seed));
  return out;
}

}  // namespace

std::string SummariseOperators(SimOperator op, const std::vector<std::uint64_t>& seeds) {
  const std::string n = std::to_string(seeds.size()) + (seeds.size() == 1 ? " demo" : " demos");
  if (seeds.empty()) return std::string(SimOperatorName(op)) + " operator, no demos";
  if (op == SimOperator::kScripted) {
    const auto v = Styles<ScriptedStyle>(seeds);
    return "scripted expert (drivers/sim/scripted_teleop.hpp), " + n + ": reaction " +
           Range(v, &ScriptedStyle::reaction_ticks, 0) + " ticks, stick speed " +
           Range(v, &ScriptedStyle::gain, 2) + " x the angle error (1/s), at most base " +
           Range(v, &ScriptedStyle::base_max, 2) + " and wrist " +
           Range(v, &ScriptedStyle::wrist_max, 2) + " rad/s, ramped at " +
           Range(v, &ScriptedStyle::accel, 1) + " rad/s^2, accepts " +
           Fixed1(ScriptedTeleop::kCentredPx) + " px, holds " +
           Range(v, &ScriptedStyle::hold_ticks, 0) + " ticks, closes at " +
           Range(v, &ScriptedStyle::close_speed, 2) + " rad/s, Stop " +
           Range(v, &ScriptedStyle::stop_ticks, 0) + " ticks after";
  }
  const auto v = Styles<ExpertStyle>(seeds);
  int wrong = 0, nudge = 0;
  for (const ExpertStyle& s : v) {
    wrong += s.wrong_start;
    nudge += s.nudge_joint >= 0;
  }
  char pad[160];
  const Joints& full = ExpertTeleop::FullStick();
  std::snprintf(pad, sizeof pad,
                "on the gamepad's deadzone %.2f and full-stick speeds base %.2f, wrist %.2f, "
                "gripper %.2f rad/s",
                ExpertTeleop::Deadzone(), full[0], full[3], full[kGripper]);
  return "human-like operator (drivers/sim/expert_teleop.hpp), " + n + ": reaction " +
         Range(v, &ExpertStyle::reaction_ticks, 0) + " ticks, push " +
         Range(v, &ExpertStyle::push, 2) + " of full stick for " +
         Range(v, &ExpertStyle::push_s, 2) + " s, lets go " + Range(v, &ExpertStyle::lead, 2) +
         " of the coast early, taps of " + Range(v, &ExpertStyle::tap_ticks, 0) +
         " ticks covering " + Range(v, &ExpertStyle::tap_share, 2) + " of the error, motor noise " +
         Range(v, &ExpertStyle::motor_noise, 2) + ", accepts " +
         Range(v, &ExpertStyle::accept_px, 1) + " px, holds " +
         Range(v, &ExpertStyle::hold_ticks, 0) + " ticks, trigger " +
         Range(v, &ExpertStyle::trigger, 2) + ", Stop " + Range(v, &ExpertStyle::stop_ticks, 0) +
         " ticks after; " + std::to_string(wrong) + " started the wrong way, " +
         std::to_string(nudge) + " leant in with shoulder or elbow; " + pad;
}

}  // namespace bc::sim
