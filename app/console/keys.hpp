#pragma once
// Keys become named actions before any screen sees them (STYLE.md 9). The
// tables here are the single source of both the dispatch and the help line,
// so the help a screen shows is the keys it answers to.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bc::app::console {

enum class ScreenId { kStation, kCollect, kTrain, kTrials, kReports };
inline constexpr int kScreenCount = 5;
std::string_view ScreenName(ScreenId id);

/// Keys as the terminal layer reports them: printable ASCII as itself, the
/// special keys below (the curses layer translates its codes to these).
enum Key : int {
  kKeyUp = 0x10000,
  kKeyDown,
  kKeyLeft,
  kKeyRight,
  kKeyPageUp,
  kKeyPageDown,
  kKeyHome,
  kKeyEnd,
  kKeyEnter,
  kKeyTab,
  kKeyBackTab,
  kKeyCtrlC,
};

enum class Action {
  // every screen
  kQuit,
  kEmergencyStop,
  kNextScreen,
  kPrevScreen,
  kGoStation,
  kGoCollect,
  kGoTrain,
  kGoTrials,
  kGoReports,
  // forms (train, trials, reports)
  kFieldUp,
  kFieldDown,
  kValueDown,
  kValueUp,
  kStart,
  kCancel,
  // collect
  kRecord,
  kStopKeep,
  kDiscardRerecord,
  kNextPlacement,
  kExpertDemo,
  kHome,
  kHalt,
  kBaseLeft,
  kBaseRight,
  kShoulderFwd,
  kShoulderBack,
  kElbowDown,
  kElbowUp,
  kWristDown,
  kWristUp,
  kRotateLeft,
  kRotateRight,
  kGripClose,
  kGripOpen,
  // trials
  kScoreSuccess,
  kScoreFailure,
  // reports
  kExport,
};

struct KeyBinding {
  int key;
  Action action;
  const char* label;  ///< key as shown on the help line; nullptr: not shown
  const char* what;   ///< what it does, on the help line
};

/// The bindings of `screen` (its own first, then the global ones).
std::vector<KeyBinding> Bindings(ScreenId screen);
/// The action `key` means on `screen`, if any.
std::optional<Action> MapKey(ScreenId screen, int key);
/// The labelled keys, global ones (e-stop first) then the screen's, whole
/// items only, within `width` columns.
std::string HelpLine(ScreenId screen, int width);

}  // namespace bc::app::console
