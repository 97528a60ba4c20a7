#pragma once
// Keys become named actions before any screen sees them (STYLE.md 9). The
// tables here are the single source of both the dispatch and the help line,
// so the help a screen shows is the keys it answers to.
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "app/console/view.hpp"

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
  kKeyF1,
};

enum class Action {
  // every screen
  kQuit,
  kEmergencyStop,
  kReleaseStop,  ///< asks "release the stop? y/n"
  kNextScreen,
  kPrevScreen,
  kGoStation,
  kGoCollect,
  kGoTrain,
  kGoTrials,
  kGoReports,
  kHelp,  ///< opens the help overlay (any key closes it)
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
  kNextPlacement,  ///< toggles left/right
  kPickOffset,     ///< cycles the intermediate offsets
  kNextBench,      ///< cycles the benches sim demos are recorded on
  kExcludeDemo,    ///< asks to exclude (or include again) the last demo
  kReplayDemo,     ///< asks to replay the last demo on the arm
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
  kRerun,  ///< reruns the placement (sim: the scene) of an aborted or e-stopped trial
  // reports
  kExport,
};

/// One key of a screen. A binding with no label is its table's previous
/// labelled binding's sibling (Right after Left, 2..5 after 1): that
/// binding's label or help names its key (KeyName), so help lists every key.
struct KeyBinding {
  enum Shown { kKeyLineAndHelp, kHelpOnly };
  int key;
  Action action;
  const char* label;           ///< key as shown on the key line and in help; nullptr: a sibling
  const char* what;            ///< what it does, briefly, on the key line ("base")
  const char* help = nullptr;  ///< what it does, in full, in the help overlay
  Shown shown = kKeyLineAndHelp;
};

/// The bindings of `screen` (its own first, then the global ones).
std::vector<KeyBinding> Bindings(ScreenId screen);
/// How help names `key`: "SPC", "Left", "PgDn", "Shift-Tab", "Ctrl-C", "F1", "b".
std::string KeyName(int key);
/// The action `key` means on `screen`, if any.
std::optional<Action> MapKey(ScreenId screen, int key);
/// True when `action` on `screen` would move the arm (record, expert demo,
/// trial, its rerun, home, teleop, re-record): refused while the stop is latched.
/// Training, scoring, aborting, halting and screen changes are not.
bool MovesArm(ScreenId screen, Action action);
/// True when `action` on `screen` ends the rig's job (keep a demo, abort a
/// trial): under a stop there is none left to end.
bool EndsRigJob(ScreenId screen, Action action);
/// The answer to a y/n question: only 'y' or 'Y' is yes.
bool ConfirmsYes(int key);
/// The labelled keys, global ones (e-stop first) then the screen's, whole
/// items only, within `width` columns.
std::string HelpLine(ScreenId screen, int width);

/// Why `action` does nothing now ("training running: c cancels"), or "" when
/// it would act. Supplied by the screen (Screen::Refusal).
using RefusalFn = std::function<std::string(Action)>;

/// The key line: "key:what" items of the screen's labelled bindings, wrapped
/// onto at most `rows` rows of `width` columns (whole items only). Order: the
/// e-stop, R when `latched`, the keys that act now, ? and q, then the keys
/// refused now (dimmed). The screen keys 1-5 are left to the tab row, which
/// shows them; R is left out while nothing is latched.
/// The last row is one column narrower than `width` (the screen's last cell
/// is not written).
std::vector<Line> KeyLines(ScreenId screen, int width, int rows, const RefusalFn& refusal,
                           bool latched);

/// The help overlay: every labelled key of `screen` with what it does, and
/// for a key refused now, why. Read from the same table as the dispatch.
std::vector<Line> HelpOverlay(ScreenId screen, const RefusalFn& refusal);

/// Terminal columns `text` (UTF-8) takes: one per character.
int DisplayWidth(const std::string& text);

/// "terminal too small (need 80x24, have WxH)" below 80x24; else "".
std::string TooSmallMessage(int cols, int rows);
inline constexpr int kMinCols = 80, kMinRows = 24;

}  // namespace bc::app::console
