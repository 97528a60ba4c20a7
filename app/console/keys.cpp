#include "app/console/keys.hpp"

namespace bc::app::console {
namespace {

const std::vector<KeyBinding>& Global() {
  static const std::vector<KeyBinding> k = {
      {' ', Action::kEmergencyStop, "SPC", "E-STOP"},
      {'1', Action::kGoStation, "1-5", "screens"},
      {'2', Action::kGoCollect, nullptr, nullptr},
      {'3', Action::kGoTrain, nullptr, nullptr},
      {'4', Action::kGoTrials, nullptr, nullptr},
      {'5', Action::kGoReports, nullptr, nullptr},
      {kKeyTab, Action::kNextScreen, nullptr, nullptr},
      {kKeyBackTab, Action::kPrevScreen, nullptr, nullptr},
      {'q', Action::kQuit, "q", "quit"},
      {kKeyCtrlC, Action::kQuit, nullptr, nullptr},
  };
  return k;
}

const std::vector<KeyBinding>& Form() {
  static const std::vector<KeyBinding> k = {
      {kKeyUp, Action::kFieldUp, "Up/Dn", "field"},
      {kKeyDown, Action::kFieldDown, nullptr, nullptr},
      {kKeyLeft, Action::kValueDown, "Lt/Rt", "value"},
      {kKeyRight, Action::kValueUp, nullptr, nullptr},
  };
  return k;
}

std::vector<KeyBinding> Own(ScreenId screen) {
  switch (screen) {
    case ScreenId::kStation:
      return {{'h', Action::kHome, "h", "home arm"}};
    case ScreenId::kCollect:
      return {
          {'r', Action::kRecord, "r", "record"},
          {kKeyEnter, Action::kStopKeep, "Enter", "stop+keep"},
          {'d', Action::kDiscardRerecord, "d", "discard+redo"},
          {'n', Action::kNextPlacement, "n", "next/placement"},
          {'e', Action::kExpertDemo, "e", "expert demo"},
          {kKeyLeft, Action::kBaseLeft, "arrows", "base/wrist"},
          {kKeyRight, Action::kBaseRight, nullptr, nullptr},
          {kKeyUp, Action::kWristUp, nullptr, nullptr},
          {kKeyDown, Action::kWristDown, nullptr, nullptr},
          {kKeyPageUp, Action::kShoulderFwd, "PgUp/Dn", "shoulder"},
          {kKeyPageDown, Action::kShoulderBack, nullptr, nullptr},
          {kKeyHome, Action::kElbowUp, "Home/End", "elbow"},
          {kKeyEnd, Action::kElbowDown, nullptr, nullptr},
          {',', Action::kRotateLeft, ",/.", "rotate"},
          {'.', Action::kRotateRight, nullptr, nullptr},
          {'c', Action::kGripClose, "c/o", "grip"},
          {'o', Action::kGripOpen, nullptr, nullptr},
          {'x', Action::kHalt, "x", "halt"},
          {'h', Action::kHome, "h", "home"},
      };
    case ScreenId::kTrain: {
      std::vector<KeyBinding> k = Form();
      k.push_back({kKeyEnter, Action::kStart, "Enter", "train"});
      k.push_back({'c', Action::kCancel, "c", "cancel"});
      return k;
    }
    case ScreenId::kTrials: {
      std::vector<KeyBinding> k = Form();
      k.push_back({kKeyEnter, Action::kStart, "Enter", "start"});
      k.push_back({'a', Action::kCancel, "a", "abort"});
      k.push_back({'y', Action::kScoreSuccess, "y/n", "score"});
      k.push_back({'n', Action::kScoreFailure, nullptr, nullptr});
      return k;
    }
    case ScreenId::kReports:
      return {{kKeyLeft, Action::kValueDown, "Lt/Rt", "format"},
              {kKeyRight, Action::kValueUp, nullptr, nullptr},
              {kKeyEnter, Action::kExport, "Enter", "export"}};
  }
  return {};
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

std::string HelpLine(ScreenId screen, int width) {
  // The global keys (e-stop first) lead, so a narrow terminal still shows them.
  std::vector<KeyBinding> shown = Global();
  const std::vector<KeyBinding> own = Own(screen);
  shown.insert(shown.end(), own.begin(), own.end());
  std::string line;
  for (const KeyBinding& b : shown) {
    if (b.label == nullptr) continue;
    std::string item = std::string(b.label) + " " + b.what;
    const std::size_t need = line.size() + (line.empty() ? 0 : 2) + item.size();
    if (static_cast<int>(need) > width) break;
    if (!line.empty()) line += "  ";
    line += item;
  }
  return line;
}

}  // namespace bc::app::console
