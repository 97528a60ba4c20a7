#pragma once
// The console without the terminal: the screens, the rig and training
// workers, and the UI thread's own store. The curses layer feeds it keys and
// draws what Draw() returns; tests drive it the same way, headless.
#include <map>
#include <array>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include "app/console/rig_worker.hpp"
#include "app/console/screens/screens.hpp"
#include "app/console/train_worker.hpp"
#include "db/store.hpp"

namespace bc::app::console {

struct ConsoleOptions {
  std::string db_path = "bcstation.db";
  std::unique_ptr<Hardware> hardware;  ///< null: the simulated arm
  std::unique_ptr<Teleop> gamepad;     ///< optional
  std::uint64_t seed = 0;              ///< sim scene seeds (stored with each demo and trial)
  /// The console's clock (notices expire by it); null: the steady clock.
  std::function<std::chrono::steady_clock::time_point()> now;
};

/// How long a notice stays on its screen when nothing else ends it first.
inline constexpr std::chrono::seconds kNoticeLife{6};

/// UI thread only (the workers behind it are thread-safe).
class ConsoleApp {
 public:
  /// Opens the store (throws StoreError) and starts the workers.
  explicit ConsoleApp(ConsoleOptions options);
  ~ConsoleApp();
  ConsoleApp(const ConsoleApp&) = delete;
  ConsoleApp& operator=(const ConsoleApp&) = delete;

  /// One key (keys.hpp codes). False when the console should close. While a
  /// question is open (snapshot().question), the key is the answer: y says
  /// yes, the stop key stops and cancels it, anything else is a no and is not
  /// acted on; Ctrl-C (kKeyCtrlC) again answers the quit question yes (a
  /// forced quit: quit_forced()). While help is open, any key closes it (the
  /// stop key also stops; Ctrl-C also quits, asking as q on the screen). While the
  /// terminal is too small (SetTerminalSize), only the stop and quit act.
  bool HandleKey(int key);
  /// One action on the current screen. False when the console should close.
  bool HandleAction(Action action);
  /// Copies the workers' state; re-reads the store only when it changed.
  void Refresh();
  /// The current screen, or the help overlay while it is open.
  View Draw() const;
  /// The key line of the current screen in its current state (KeyLines),
  /// or, while a question is open, the modal line: the question whole
  /// (wrapped within `width`, as many rows as it needs) and its answers.
  std::vector<Line> KeyLine(int width, int rows) const;
  /// The terminal's size, before each key and draw: below 80x24 only the
  /// stop and quit act (an open question other than quit's is cancelled).
  void SetTerminalSize(int cols, int rows);
  /// What a too-small terminal shows, within `width` columns: the stop's
  /// state first, the quit question if open, the size, the last notice.
  std::vector<Line> TooSmallView(int width) const;
  /// After HandleKey returned false on a quit question's yes: what the quit
  /// keeps ("the demo was kept as cut short (34 frames)"), for stderr.
  const std::string& quit_note() const { return quit_note_; }
  /// True when the quit was forced by Ctrl-C over the quit question (the
  /// process then exits 130, as interrupted).
  bool quit_forced() const { return quit_forced_; }
  bool help_open() const { return help_open_; }
  /// True once after a question that must be answered by a key typed after
  /// it showed: the terminal loop then drops keys already typed.
  bool TakeTypeaheadDrop() { return std::exchange(drop_typeahead_, false); }
  ScreenId screen() const { return screen_; }
  const StationSnapshot& snapshot() const { return snapshot_; }
  void set_colour_mode(std::string mode) { snapshot_.colour_mode = std::move(mode); }
  /// Ends a demo in progress (kept, cut short), cancels training, joins the workers.
  void Shutdown();

 private:
  void Execute(const Command& c);
  /// The notice on screen (snapshot().notice), made for the current screen
  /// now; `refused`: it is that key's refusal, and lasts while it holds.
  void SetNotice(std::string text, std::optional<Action> refused = std::nullopt);
  /// Drops the notice once it is no longer true: another screen, older than
  /// kNoticeLife, or a refusal that no longer holds. The quit question's
  /// text follows the state it asks about. Each Refresh and key.
  void ExpireMessages();
  std::vector<Line> QuestionLines(int width) const;
  /// Closes the open question, if any, because a stop latched.
  void CancelQuestion();
  static const char* JobName(RigJob job);
  /// The stop's part of the rig status, into the snapshot.
  void CopyStop(const RigStatus& rs);
  void LoadStore();
  void LoadReference();
  /// The first frame of a complete demo at `offset` (the scene to set up), if any.
  std::optional<Frame> FirstFrameAt(double offset);

  /// What keeps the notice true: where and when it was made, and the key
  /// whose refusal it is, if any.
  struct HeldNotice {
    ScreenId screen = ScreenId::kStation;
    std::chrono::steady_clock::time_point made{};
    std::optional<Action> refused;
  };
  std::chrono::steady_clock::time_point Now() const;

  bool drop_typeahead_ = false;
  std::string quit_note_;
  bool quit_forced_ = false;
  std::function<std::chrono::steady_clock::time_point()> now_;
  HeldNotice notice_;
  std::string db_path_;
  db::Store store_;  // the UI thread's connection
  RigWorker rig_;
  TrainWorker trainer_;
  std::array<std::unique_ptr<Screen>, kScreenCount> screens_;
  CollectScreen* collect_ = nullptr;
  ScreenId screen_ = ScreenId::kStation;
  StationSnapshot snapshot_;
  /// Each demo's exclusion as the store last said (LoadStore).
  std::map<std::int64_t, std::optional<DemoInfo::Exclusion>> exclusions_;
  std::uint64_t seen_rig_version_ = ~0ull, seen_train_version_ = ~0ull;
  std::string seen_rig_notice_;
  double reference_offset_ = 99.0;
  bool help_open_ = false;
};

}  // namespace bc::app::console
