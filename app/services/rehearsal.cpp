#include "app/services/rehearsal.hpp"

#include <chrono>
#include <cstdio>
#include <thread>

#include "app/common/error.hpp"
#include "app/services/benches.hpp"
#include "app/services/provenance.hpp"
#include "drivers/ssc32/serial_port.hpp"
#include "engine/homing.hpp"

namespace bc::app {
namespace {

constexpr int kHomeTicks = 80;  ///< 8 s: the longest way home at the clamp's step

bool Stopped(const std::atomic<bool>* stop) { return stop != nullptr && stop->load(); }

void Say(const RigLog& log, const std::string& line) {
  if (log) log(line);
}

}  // namespace

std::unique_ptr<rehearsal::RehearsalRig> OpenRehearsal(const RehearsalFlags& flags, bool connect) {
  if (!ssc32::IsSupportedBaud(flags.baud)) {
    throw CliError("--baud " + std::to_string(flags.baud) +
                   ": the SSC-32U runs at 9600, 38400 or 115200");
  }
  rehearsal::RehearsalOptions o;
  o.board.baud = flags.baud;
  o.board.servos = rehearsal::RehearsalServos();
  for (const std::string& spec : flags.wire_faults) {
    std::string why;
    const auto f = rehearsal::ParseWireFault(spec, why);
    if (!f) throw CliError("--wire-fault " + why);
    o.board.faults.push_back(*f);
  }
  if (flags.camera_latency_ms < 0 || flags.camera_latency_ms > static_cast<int>(kTickMs)) {
    throw CliError("--camera-latency must be 0..100 ms");
  }
  o.sim.camera_latency_ms = flags.camera_latency_ms;
  o.connect = connect;
  o.bring_up_pause = flags.bring_up_pause;
  try {
    if (!flags.calibration.empty()) o.calibration = ssc32::Calibration::Load(flags.calibration);
    return std::make_unique<rehearsal::RehearsalRig>(std::move(o));
  } catch (const std::exception& e) {
    throw CliError(std::string("rehearsal: ") + e.what());
  }
}

Status ReadyArm(rehearsal::RehearsalRig& rig, const std::atomic<bool>* stop, const RigLog& log,
                double reconnect_s, const Joints& goal) {
  ssc32::Ssc32Arm& arm = *rig.driver();
  // After a fault the board may be away (an unplugged adapter, a board
  // rebooting after a brown-out) or answering again with its pulses gone:
  // ask until it answers, reconnecting a dropped port, for `reconnect_s`.
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(reconnect_s));
  bool said = false;
  for (;;) {
    Joints probe{};
    Status s = arm.Read(probe);
    if (s.code() == StatusCode::kDisconnected) {
      if (!said) Say(log, "arm: " + s.what() + "; waiting for the adapter to come back");
      said = true;
      if (const Status back = arm.Reconnect(); back) {
        Say(log, "arm: reconnected (" + arm.firmware() + ")");
        continue;
      }
    } else if (s || arm.NeedsBringUp()) {
      break;  // answering: ready, or its servos need bringing up
    } else if (!said) {
      Say(log, "arm: " + s.what() + "; asking again");
      said = true;
    }
    if (Stopped(stop))
      return Status::Fault(StatusCode::kInterrupted, "interrupted by the operator");
    if (std::chrono::steady_clock::now() >= until) return s;
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  if (arm.NeedsBringUp()) {
    // As the operator would before confirming: the limp arm put at its park
    // pose by hand, so that no first move jumps from wherever it fell.
    if (rig.RestLimpArmAtPark()) Say(log, "arm: the limp arm put by hand at its park pose");
    Say(log, "arm: servos without a pulse; bringing them up one at a time from the park pose (" +
                 ssc32::ParkText(arm.calibration()) + ")");
    if (const Status up = arm.BringUp([stop] { return Stopped(stop); }); !up) return up;
  }
  WallClock clock;
  const HomeResult h = DriveTo(arm, clock, goal, kHomeTicks, [stop] { return Stopped(stop); });
  if (h.cancelled) return Status::Fault(StatusCode::kInterrupted, "interrupted by the operator");
  if (!h.status) return h.status;
  if (h.worst_rad > kArrivedRad) {
    return Status::Fault("home: NOT at the pose asked: " + std::string(kJointNames[h.worst_joint]) +
                         " " + std::to_string(h.worst_rad) + " rad off");
  }
  return Status::Ok();
}

std::vector<DemoInfo> CollectRehearsalDemos(
    db::Store& store, rehearsal::RehearsalRig& rig, int count, const PlacementPlan& plan,
    std::uint64_t seed, const std::function<void(const CollectProgress&)>& progress,
    const std::atomic<bool>* stop, const sim::Bench& bench, sim::SimOperator op, const RigLog& log,
    std::string* failed) {
  if (count < 1) throw CliError("--count must be at least 1");
  const std::string bench_id = RecordBench(store, bench);
  std::vector<DemoInfo> out;
  for (int i = 0; i < count && !Stopped(stop); ++i) {
    const std::uint64_t demo_seed = DeriveSeed(seed, static_cast<std::uint64_t>(i));
    rig.PlaceScene(plan.OffsetFor(i), demo_seed, bench);
    if (const Status ready = ReadyArm(rig, stop, log); !ready) {
      if (failed != nullptr && !Stopped(stop))
        *failed = "arm not ready for demo " + std::to_string(i + 1) + ": " + ready.what();
      break;
    }
    const std::unique_ptr<Teleop> expert = rig.Operator(op, demo_seed);
    DemoInfo info;
    info.bench = bench_id;
    info.offset = rig.offset();
    info.placement = PlacementLabel(info.offset);
    info.operator_name = sim::SimOperatorDemoName(op);
    info.source = op == sim::SimOperator::kScripted ? kSourceSimScripted : kSourceSimOperator;
    info.driver = kRehearsalDriver;
    info.seed = demo_seed;
    info.config = rig.ConfigJson();
    info.notes = expert->Describe();
    WallClock clock;
    const RecordResult r =
        RecordDemoToStore(store, *rig.driver(), rig.camera(), *expert, clock, info, {}, stop);
    out.push_back(r.info);
    if (progress) progress({i + 1, count, r.info});
  }
  return out;
}

TrialResult RunRehearsalTrialAndStore(db::Store& store, rehearsal::RehearsalRig& rig,
                                      const ModelRecord& model, const SimTrialRequest& request,
                                      const RigLog& log, const std::atomic<bool>* abort) {
  const sim::Bench bench = request.bench ? *request.bench : BenchOfModel(store, model);
  const std::string bench_id = RecordBench(store, bench);
  rig.PlaceScene(request.offset, request.seed, bench);
  TrialResult r;
  if (r.status = ReadyArm(rig, abort, log); !r.status) return r;
  GroundTruthJudge judge([&rig] { return rig.Truth(); });
  TrialInfo info;
  info.experiment_id = request.experiment_id;
  info.offset = rig.offset();
  info.placement = PlacementLabel(info.offset);
  info.driver = kRehearsalDriver;
  info.seed = request.seed;
  info.bench = bench_id;
  TrialOptions options = request.options;
  options.store_frames = request.store_frames;
  WallClock clock;
  r = RunTrialAndStore(store, model, *rig.driver(), rig.camera(), clock, judge, info, options,
                       abort);
  return r;
}

}  // namespace bc::app
