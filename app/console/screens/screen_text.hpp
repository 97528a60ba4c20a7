#pragma once
// What the console's screens share: text of a pose, a demo, a trial or a
// model; form fields and their choices; what the rig is busy with. For the
// screen files of this folder only.
#include <string>

#include "app/console/screens/screens.hpp"

namespace bc::app::console {

inline constexpr const char* kControlledStop =
    "a controlled stop (USB and this program); the emergency stop is cutting servo power (VS)";

inline constexpr int kDemoChoices[] = {1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64};

inline constexpr int kEpochChoices[] = {1, 2, 5, 10, 20, 30, 50};

inline constexpr int kMinStepChoices[] = {20, 100, 300, 1000};

inline constexpr const char* kRepNames[] = {"delta", "position", "both"};

std::string Fmt(const char* f, double v);

std::string Seconds(double s);

void AddJoints(View& v, const StationSnapshot& s);

/// "base +0.20 shoulder -0.25 ..." of `q`, long or short joint names.
std::string PoseText(const Joints& q, bool short_names);

/// The first stop on hardware says what the software stop is (docs/hardware.md).
bool ExplainStop(const StationSnapshot& s);

/// What the stop did, for the body of a screen (the header has the pose).
std::string EstopLine(const StationSnapshot& s);

void AddFault(View& v, const StationSnapshot& s);

std::string JobText(const StationSnapshot& s);

std::string DemoLine(const DemoInfo& d);

std::string TrialLine(const TrialInfo& t);

Style OutcomeStyle(TrialOutcome o);

std::string ModelLine(const ModelSummary& m);

void AddField(View& v, bool selected, const std::string& name, const std::string& value);

int Step(int index, int count, Action a);

/// Up/Down between a form's fields (wrapping); false for any other action.
bool MoveField(Action a, int& field, int count);

int CompleteDemos(const StationSnapshot& s);

/// The cut-short count of a placement row: a demo still being recorded there
/// is not cut short (an earlier session's orphan is).
int CutShort(const PlacementCounts& c, const StationSnapshot& s);

bool Recording(const PlacementCounts& c, const StationSnapshot& s);

/// Why a key that moves the rig waits: the job in progress, or "" when idle.
std::string Busy(const StationSnapshot& s);

}  // namespace bc::app::console
