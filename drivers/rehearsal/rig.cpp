#include "drivers/rehearsal/rig.hpp"

#include <nlohmann/json.hpp>
#include <thread>

namespace bc::rehearsal {
namespace {

/// The simulated operator behind the world's lock: it reads the world (as a
/// person watching the arm does) while the board's thread moves the servos.
class LockedTeleop final : public Teleop {
 public:
  LockedTeleop(std::unique_ptr<Teleop> inner, std::mutex& world)
      : inner_(std::move(inner)), world_(world) {}
  Status Poll(TeleopCommand& out) override {
    std::lock_guard lock(world_);
    return inner_->Poll(out);
  }
  std::string Describe() const override { return inner_->Describe(); }

 private:
  std::unique_ptr<Teleop> inner_;
  std::mutex& world_;
};

/// Each joint's angle when the servos get `pulses` (through their true mapping).
Joints AnglesOf(const ssc32::Calibration& servos, const std::array<int, kJointCount>& pulses) {
  Joints q{};
  for (int j = 0; j < kJointCount; ++j) q[j] = servos.PulseToAngle(j, pulses[j]);
  return q;
}

}  // namespace

ssc32::Calibration RehearsalServos() {
  ssc32::Calibration c = ssc32::Calibration::Default();
  std::array<int, kJointCount> park{};
  for (int j = 0; j < kJointCount; ++j) park[j] = c.AngleToPulse(j, sim::kStartPose[j]);
  c.set_park(park);
  return c;
}

std::int64_t SteadyClock::NowMs() const {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() -
                                                               start_)
      .count();
}

bool SteadyClock::WaitNextTick() {
  std::this_thread::sleep_for(std::chrono::milliseconds(kTickMs));
  return true;
}

RehearsalRig::RehearsalRig(RehearsalOptions options) : options_(std::move(options)) {
  const ssc32::Calibration& servos = options_.board.servos;
  const ssc32::Calibration driver_cal = options_.calibration.value_or(servos);
  // The operator left the limp arm at the park pose the driver will bring up.
  const auto& park = driver_cal.park() ? driver_cal.park() : servos.park();
  park_ = park ? AnglesOf(servos, *park) : sim::kStartPose;
  sim::SimOptions sim = options_.sim;
  sim.start_pose = park_;
  sim.horns_start = park_;
  world_ = std::make_unique<sim::SimWorld>(-1.0, 0, clock_, sim);
  board_ = std::make_unique<SimBoard>(options_.board, world_mutex_);
  {
    std::lock_guard lock(world_mutex_);
    board_->Attach(&world_->arm());
  }
  if (!options_.connect) return;
  ssc32::Ssc32Options so;
  so.port = board_->port();
  so.baud = options_.board.baud;
  so.calibration = driver_cal;
  so.reply_timeout = options_.reply_timeout;
  so.bring_up_pause = options_.bring_up_pause;
  driver_ = std::make_unique<ssc32::Ssc32Arm>(std::move(so));
}

RehearsalRig::~RehearsalRig() {
  driver_.reset();  // before the board: its port goes first, as on an unplug
  board_.reset();
}

void RehearsalRig::PlaceScene(double offset, std::uint64_t seed, const sim::Bench& bench) {
  std::lock_guard lock(world_mutex_);
  // The servos stay: the new world's pulses and horns are the old one's.
  RebuildLocked(offset, seed, bench, world_->arm().Pulses(), world_->arm().Current());
}

bool RehearsalRig::RestLimpArmAtPark() {
  for (int j = 0; j < kJointCount; ++j) {
    if (board_->Pulse(options_.board.servos.Channel(j)) != 0) return false;  // driven: not by hand
  }
  std::lock_guard lock(world_mutex_);
  RebuildLocked(world_->offset(), world_->seed(), world_->options().bench, park_, park_);
  return true;
}

void RehearsalRig::RebuildLocked(double offset, std::uint64_t seed, const sim::Bench& bench,
                                 const Joints& pulses, const Joints& horns) {
  sim::SimOptions sim = options_.sim;
  sim.bench = bench;
  sim.start_pose = pulses;
  sim.horns_start = horns;
  auto next = std::make_unique<sim::SimWorld>(offset, seed, clock_, sim);
  board_->Attach(&next->arm());
  world_ = std::move(next);
}

Status RehearsalRig::LockedCamera::Grab(Frame& out) {
  std::lock_guard lock(rig_.world_mutex_);
  return rig_.world_->camera().Grab(out);
}

GroundTruth RehearsalRig::Truth() const {
  std::lock_guard lock(world_mutex_);
  return world_->Truth();
}

GroundTruth RehearsalRig::TruthAt(const Joints& q) const {
  std::lock_guard lock(world_mutex_);
  return world_->TruthAt(q);
}

Joints RehearsalRig::Horns() const {
  std::lock_guard lock(world_mutex_);
  return world_->arm().Current();
}

double RehearsalRig::offset() const {
  std::lock_guard lock(world_mutex_);
  return world_->offset();
}

std::unique_ptr<Teleop> RehearsalRig::Operator(sim::SimOperator op, std::uint64_t seed) {
  std::lock_guard lock(world_mutex_);
  return std::make_unique<LockedTeleop>(sim::MakeSimOperator(op, *world_, seed), world_mutex_);
}

std::string RehearsalRig::ConfigJson() const {
  nlohmann::json j;
  {
    std::lock_guard lock(world_mutex_);
    j = nlohmann::json::parse(world_->ConfigJson());
  }
  j["driver"] = "rehearsal";
  nlohmann::json faults = nlohmann::json::array();
  for (const WireFault& f : options_.board.faults) faults.push_back(ToString(f));
  const ssc32::Calibration& cal = options_.calibration.value_or(options_.board.servos);
  j["rehearsal"] = {{"baud", options_.board.baud},
                    {"reply_latency_us", options_.board.reply_latency.count()},
                    {"wire_faults", faults},
                    {"calibration", cal.Hash()},
                    {"servos", options_.board.servos.Hash()}};
  return j.dump();
}

std::string RehearsalRig::Describe() const {
  return "rehearsal: " + (driver_ ? driver_->Describe() : std::string("ssc32 ") + board_->port()) +
         " over a simulated SSC-32U at " + std::to_string(options_.board.baud) + " baud";
}

}  // namespace bc::rehearsal
