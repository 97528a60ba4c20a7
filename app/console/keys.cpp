#include "app/console/keys.hpp"

#include <algorithm>

namespace bc::app::console {
namespace {

const std::vector<KeyBinding>& Global() {
  static const std::vector<KeyBinding> k = {
      {' ', Action::kEmergencyStop, "SPC", "STOP",
       "emergency stop: hold the arm where it is and latch (every screen)"},
      {'R', Action::kReleaseStop, "R", "release",
       "release a latched stop (asks y/n; nothing moves)"},
      {'1', Action::kGoStation, "1-5", "screens",
       "1 Station 2 Collect 3 Train 4 Trials 5 Reports; Tab/Shift-Tab next/prev"},
      {'2', Action::kGoCollect, nullptr, nullptr},
      {'3', Action::kGoTrain, nullptr, nullptr},
      {'4', Action::kGoTrials, nullptr, nullptr},
      {'5', Action::kGoReports, nullptr, nullptr},
      {kKeyTab, Action::kNextScreen, nullptr, nullptr},
      {kKeyBackTab, Action::kPrevScreen, nullptr, nullptr},
      {'?', Action::kHelp, "?", "help", "this help (also F1); any key closes it"},
      {kKeyF1, Action::kHelp, nullptr, nullptr},
      {'q', Action::kQuit, "q", "quit", "quit (also Ctrl-C); asks first while something runs"},
      {kKeyCtrlC, Action::kQuit, nullptr, nullptr},
  };
  return k;
}

const std::vector<KeyBinding>& Form() {
  static const std::vector<KeyBinding> k = {
      {kKeyUp, Action::kFieldUp, "Up/Dn", "field", "Up/Down: previous / next field"},
      {kKeyDown, Action::kFieldDown, nullptr, nullptr},
      {kKeyLeft, Action::kValueDown, "Lt/Rt", "value", "Left/Right: the selected field's value"},
      {kKeyRight, Action::kValueUp, nullptr, nullptr},
  };
  return k;
}

std::vector<KeyBinding> Own(ScreenId screen) {
  switch (screen) {
    case ScreenId::kStation:
      return {{'h', Action::kHome, "h", "home arm", "drive the arm to the start pose"}};
    case ScreenId::kCollect:
      return {
          {'r', Action::kRecord, "r", "record", "record a demo, driven by these keys"},
          {kKeyEnter, Action::kStopKeep, "Enter", "keep", "stop and keep the demo"},
          {'d', Action::kDiscardRerecord, "d", "redo", "discard it and record again"},
          {'e', Action::kExpertDemo, "e", "expert", "the scripted expert records one (sim)"},
          {'n', Action::kNextPlacement, "n", "side", "placement: toggle left / right"},
          {'p', Action::kPickOffset, "p", "offset", "placement: next intermediate offset"},
          // In help only: the key rows are full; the screen's header
          // shows the bench and "b bench".
          {'b', Action::kNextBench, "b/X/P", "bench",
           "b next sim bench; X excludes, P replays the last demo (each asks)",
           KeyBinding::kHelpOnly},
          {'X', Action::kExcludeDemo, nullptr,
           nullptr},  // on b's help line; "X exclude" in the header
          {'P', Action::kReplayDemo, nullptr,
           nullptr},  // on b's help line; "P replay" in the header
          {kKeyLeft, Action::kBaseLeft, "\u2190\u2192", "base", "Left/Right: base (turn)"},
          {kKeyRight, Action::kBaseRight, nullptr, nullptr},
          {kKeyUp, Action::kWristUp, "\u2191\u2193", "wrist", "Up/Down: wrist (tilt)"},
          {kKeyDown, Action::kWristDown, nullptr, nullptr},
          {kKeyPageUp, Action::kShoulderFwd, "PgUp/Dn", "shoulder", "PgUp/PgDn: shoulder fwd/back"},
          {kKeyPageDown, Action::kShoulderBack, nullptr, nullptr},
          {kKeyHome, Action::kElbowUp, "Home/End", "elbow", "Home/End: elbow up/down"},
          {kKeyEnd, Action::kElbowDown, nullptr, nullptr},
          {',', Action::kRotateLeft, ",.", "rotate", ",/.: wrist rotate left/right"},
          {'.', Action::kRotateRight, nullptr, nullptr},
          {'c', Action::kGripClose, "c/o", "grip", "gripper close (once) / open"},
          {'o', Action::kGripOpen, nullptr, nullptr},
          {'x', Action::kHalt, "x", "halt", "stop every joint the keys are moving"},
          {'h', Action::kHome, "h", "home", "drive the arm to the start pose"},
      };
    case ScreenId::kTrain: {
      std::vector<KeyBinding> k = Form();
      k.push_back(
          {kKeyEnter, Action::kStart, "Enter", "train", "train the plan in the background"});
      k.push_back({'c', Action::kCancel, "c", "cancel", "cancel the training run"});
      return k;
    }
    case ScreenId::kTrials: {
      std::vector<KeyBinding> k = Form();
      k.push_back({kKeyEnter, Action::kStart, "Enter", "start",
                   "run trials/Enter 10 s trials (hardware: next, once placed)"});
      k.push_back(
          {'a', Action::kCancel, "a", "abort", "abort the trial (not counted) and end its series"});
      k.push_back({'r', Action::kRerun, "r", "rerun",
                   "rerun an aborted or e-stopped trial (sim: its scene)"});
      k.push_back({'y', Action::kScoreSuccess, "y/n", "score",
                   "score a hardware trial: settled on the plant yes / no"});
      k.push_back({'n', Action::kScoreFailure, nullptr, nullptr});
      return k;
    }
    case ScreenId::kReports:
      return {{kKeyLeft, Action::kValueDown, "Lt/Rt", "format",
               "Left/Right: export format (CSV, LaTeX, Markdown)"},
              {kKeyRight, Action::kValueUp, nullptr, nullptr},
              {kKeyEnter, Action::kExport, "Enter", "export", "write Table I to the path shown"}};
  }
  return {};
}

/// Where a binding goes on the key line.
enum class Rank { kFirst, kLatch, kActs, kLast, kRefused, kOff };

Rank RankOf(const KeyBinding& b, const RefusalFn& refusal, bool latched) {
  switch (b.action) {
    case Action::kEmergencyStop:
      return Rank::kFirst;
    case Action::kReleaseStop:
      return latched ? Rank::kLatch : Rank::kOff;
    case Action::kGoStation:
    case Action::kNextScreen:
      return Rank::kOff;  // the tab row shows the screen keys
    case Action::kHelp:
    case Action::kQuit:
      return Rank::kLast;
    default:
      return refusal && !refusal(b.action).empty() ? Rank::kRefused : Rank::kActs;
  }
}

}  // namespace

std::string_view ScreenName(ScreenId id) {
  switch (id) {
    case ScreenId::kStation:
      return "Station";
    case ScreenId::kCollect:
      return "Collect";
    case ScreenId::kTrain:
      return "Train";
    case ScreenId::kTrials:
      return "Trials";
    case ScreenId::kReports:
      return "Reports";
  }
  return "?";
}

std::vector<KeyBinding> Bindings(ScreenId screen) {
  std::vector<KeyBinding> all = Own(screen);
  const auto& g = Global();
  all.insert(all.end(), g.begin(), g.end());
  return all;
}

std::optional<Action> MapKey(ScreenId screen, int key) {
  // A screen's own binding wins over a global one for the same key.
  for (const KeyBinding& b : Bindings(screen)) {
    if (b.key == key) return b.action;
  }
  return std::nullopt;
}

bool MovesArm(ScreenId screen, Action action) {
  switch (action) {
    case Action::kRecord:
    case Action::kExpertDemo:
    case Action::kDiscardRerecord:  // starts the next demo
    case Action::kHome:
    case Action::kBaseLeft:
    case Action::kBaseRight:
    case Action::kShoulderFwd:
    case Action::kShoulderBack:
    case Action::kElbowDown:
    case Action::kElbowUp:
    case Action::kWristDown:
    case Action::kWristUp:
    case Action::kRotateLeft:
    case Action::kRotateRight:
    case Action::kGripClose:
    case Action::kGripOpen:
    case Action::kRerun:
      return true;
    case Action::kStart:  // a trial moves the arm; training does not
      return screen == ScreenId::kTrials;
    default:
      return false;
  }
}

bool EndsRigJob(ScreenId screen, Action action) {
  return (screen == ScreenId::kCollect && action == Action::kStopKeep) ||
         (screen == ScreenId::kTrials && action == Action::kCancel);
}

std::string KeyName(int key) {
  switch (key) {
    case ' ':
      return "SPC";
    case kKeyUp:
      return "Up";
    case kKeyDown:
      return "Down";
    case kKeyLeft:
      return "Left";
    case kKeyRight:
      return "Right";
    case kKeyPageUp:
      return "PgUp";
    case kKeyPageDown:
      return "PgDn";
    case kKeyHome:
      return "Home";
    case kKeyEnd:
      return "End";
    case kKeyEnter:
      return "Enter";
    case kKeyTab:
      return "Tab";
    case kKeyBackTab:
      return "Shift-Tab";
    case kKeyCtrlC:
      return "Ctrl-C";
    case kKeyF1:
      return "F1";
    default:
      return key > 32 && key < 127 ? std::string(1, static_cast<char>(key)) : "?";
  }
}

bool ConfirmsYes(int key) { return key == 'y' || key == 'Y'; }

std::string HelpLine(ScreenId screen, int width) {
  const std::vector<Line> lines = KeyLines(screen, width, 1, nullptr, false);
  return lines.empty() ? "" : lines.front().Text();
}

int DisplayWidth(const std::string& text) {
  int n = 0;
  for (const unsigned char c : text) n += (c & 0xC0) != 0x80;
  return n;
}

std::vector<Line> KeyLines(ScreenId screen, int width, int rows, const RefusalFn& refusal,
                           bool latched) {
  std::vector<KeyBinding> all = Global();
  const std::vector<KeyBinding> own = Own(screen);
  all.insert(all.end(), own.begin(), own.end());
  std::vector<std::pair<Rank, KeyBinding>> ranked;
  for (const KeyBinding& b : all) {
    if (b.label == nullptr || b.shown == KeyBinding::kHelpOnly) continue;
    const Rank r = RankOf(b, refusal, latched);
    if (r != Rank::kOff) ranked.emplace_back(r, b);
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  struct Item {
    std::string text;
    int width;
    std::size_t order;  // in `ranked`
    Style style;
  };
  std::vector<Item> items;
  for (const auto& [rank, b] : ranked) {
    std::string text = std::string(b.label) + ":" + b.what;
    const int w = DisplayWidth(text);
    items.push_back(
        {std::move(text), w, items.size(), rank == Rank::kRefused ? Style::kDim : Style::kNormal});
  }
  const auto room = [&](std::size_t r) {
    return static_cast<int>(r) + 1 == rows ? width - 1 : width;
  };
  // First fit (each item on the first row with room); false when one is left out.
  const auto pack = [&](const std::vector<Item>& order, std::vector<std::vector<Item>>& out) {
    out.clear();
    std::vector<int> used;
    bool all_in = true;
    for (const Item& it : order) {
      std::size_t r = 0;
      while (r < out.size() && used[r] + 1 + it.width > room(r)) ++r;
      if (r == out.size()) {
        if (static_cast<int>(out.size()) >= rows || it.width > room(r)) {
          all_in = false;
          continue;
        }
        out.emplace_back();
        used.push_back(-1);
      }
      out[r].push_back(it);
      used[r] += 1 + it.width;
    }
    return all_in;
  };
  std::vector<std::vector<Item>> packed;
  if (!pack(items, packed)) {
    // In rank order some key is left out: pack the widest first instead (it
    // fits more), then keep the rank order within each row.
    std::vector<Item> widest = items;
    std::stable_sort(widest.begin(), widest.end(),
                     [](const Item& a, const Item& b) { return a.width > b.width; });
    std::vector<std::vector<Item>> dense;
    if (pack(widest, dense)) {
      for (auto& row : dense) {
        std::sort(row.begin(), row.end(),
                  [](const Item& a, const Item& b) { return a.order < b.order; });
      }
      std::vector<std::vector<Item>> sorted = dense;
      std::sort(sorted.begin(), sorted.end(),
                [](const auto& a, const auto& b) { return a.front().order < b.front().order; });
      const auto fits = [&](const std::vector<std::vector<Item>>& rs) {
        for (std::size_t r = 0; r < rs.size(); ++r) {
          int w = -1;
          for (const Item& it : rs[r]) w += 1 + it.width;
          if (w > room(r)) return false;
        }
        return true;
      };
      packed = fits(sorted) ? std::move(sorted) : std::move(dense);
    }
  }
  std::vector<Line> lines;
  for (const auto& row : packed) {
    Line l;
    for (const Item& it : row) {
      if (!l.spans.empty()) l.Add(" ");
      l.Add(it.text, it.style);
    }
    lines.push_back(std::move(l));
  }
  return lines;
}

std::vector<Line> HelpOverlay(ScreenId screen, const RefusalFn& refusal) {
  std::vector<Line> lines;
  lines.emplace_back("Keys of " + std::string(ScreenName(screen)) + " (any key closes this)",
                     Style::kHeading);
  // Every labelled binding of the table the dispatch reads (Bindings), the
  // ones the key rows leave out included; a sibling is named by its
  // labelled binding's line.
  for (const KeyBinding& b : Bindings(screen)) {
    if (b.label == nullptr) continue;
    std::string label = b.label;
    label.resize(label.size() + std::max(0, 9 - DisplayWidth(label)), ' ');
    Line l;
    l.Add(label, Style::kBold);
    l.Add(b.help != nullptr ? b.help : b.what);
    // Beside the text when the line still fits the narrowest terminal,
    // else under it (beside, it was cut at 80 columns).
    const std::string why = refusal ? refusal(b.action) : "";
    const std::string now = "now: " + why;
    const int used = DisplayWidth(label) + DisplayWidth(b.help != nullptr ? b.help : b.what);
    if (!why.empty() && used + 2 + DisplayWidth(now) <= kMinCols) {
      l.Add("  " + now, Style::kDim);
      lines.push_back(l);
    } else {
      lines.push_back(l);
      if (!why.empty()) lines.emplace_back(std::string(9, ' ') + now, Style::kDim);
    }
  }
  return lines;
}

std::string TooSmallMessage(int cols, int rows) {
  if (cols >= kMinCols && rows >= kMinRows) return "";
  return "terminal too small (need " + std::to_string(kMinCols) + "x" + std::to_string(kMinRows) +
         ", have " + std::to_string(cols) + "x" + std::to_string(rows) + ")";
}

}  // namespace bc::app::console
