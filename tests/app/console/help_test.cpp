// The help a new operator leans on, headless: the `?` overlay lists every key
// of the screen from the key table, the key line wraps with what acts now
// first, refused keys say why, quitting asks when something would be lost, and
// a small terminal is told so.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "app/console/console_app.hpp"
#include "app/console/keys.hpp"
#include "app/console/screens/screens.hpp"

namespace bc::app::console {
namespace {

template <class T>
const T* Find(const std::vector<Command>& out) {
  for (const Command& c : out) {
    if (const T* t = std::get_if<T>(&c)) return t;
  }
  return nullptr;
}

std::string Text(const std::vector<Line>& lines) {
  std::string t;
  for (const Line& l : lines) t += l.Text() + "\n";
  return t;
}

StationSnapshot Idle() {
  StationSnapshot s;
  s.demos = {{"left", 5, 0, 0, 0}, {"right", 5, 0, 0, 0}};
  s.models = {{1, ActionRep::kDelta, 2, 1e-3, {0, 0}, {}}};
  return s;
}

/// The text of the notice `action` on `screen` gives in state `s` ("" if none).
std::string Why(Screen& screen, Action action, const StationSnapshot& s) {
  std::vector<Command> out;
  Dispatch(screen, action, s, out);
  const cmd::Notice* n = Find<cmd::Notice>(out);
  return n != nullptr ? n->text : "";
}

TEST(Help, OverlayListsEveryLabelledKeyOfEachScreenFromTheTable) {
  for (int i = 0; i < kScreenCount; ++i) {
    const auto id = static_cast<ScreenId>(i);
    const std::string overlay = Text(HelpOverlay(id, nullptr));
    int labelled = 0;
    for (const KeyBinding& b : Bindings(id)) {
      if (b.label == nullptr) continue;
      ++labelled;
      EXPECT_NE(overlay.find(std::string("\n") + b.label), std::string::npos)
          << ScreenName(id) << " lacks " << b.label << "\n"
          << overlay;
    }
    EXPECT_EQ(static_cast<int>(HelpOverlay(id, nullptr).size()), labelled + 1);  // + the title
    // It fits a 80x24 terminal: the tab row, the body, the two key rows.
    EXPECT_LE(HelpOverlay(id, nullptr).size(), 21u) << ScreenName(id);
  }
  EXPECT_EQ(MapKey(ScreenId::kTrain, '?'), Action::kHelp);
  EXPECT_EQ(MapKey(ScreenId::kCollect, kKeyF1), Action::kHelp);
}

/// `text` split at spaces, slashes, colons, commas, semicolons and brackets.
std::vector<std::string> Words(const std::string& text) {
  std::vector<std::string> words;
  std::string w;
  for (const char c : text + " ") {
    if (std::string(" /:,;()").find(c) != std::string::npos) {
      if (!w.empty()) words.push_back(w);
      w.clear();
    } else {
      w += c;
    }
  }
  return words;
}

// b (bench) was bound on Collect but missing from ?: every key a screen
// answers to is in its help, read from the table the dispatch reads. A key
// without a label of its own (Right after Left, 2..5 after 1) is named by
// the line of the labelled key before it.
TEST(Help, EveryBoundKeyOfEveryScreenIsInHelp) {
  for (int i = 0; i < kScreenCount; ++i) {
    const auto id = static_cast<ScreenId>(i);
    const std::vector<Line> overlay = HelpOverlay(id, nullptr);
    const KeyBinding* group = nullptr;  // the labelled binding a sibling belongs to
    for (const KeyBinding& b : Bindings(id)) {
      if (b.label != nullptr) group = &b;
      ASSERT_NE(group, nullptr) << ScreenName(id) << ": " << KeyName(b.key) << " has no label";
      // The group's line in the overlay: its label, then its help.
      std::string line;
      for (const Line& l : overlay) {
        if (l.Text().rfind(std::string(group->label) + " ", 0) == 0) line = l.Text();
      }
      ASSERT_FALSE(line.empty()) << ScreenName(id) << " lacks " << group->label << "\n"
                                 << Text(overlay);
      if (b.label != nullptr) continue;
      const std::string name = KeyName(b.key);
      const bool named = name.size() == 1 && !std::isalnum(static_cast<unsigned char>(name[0]))
                             ? std::string(group->label).find(name) != std::string::npos
                             : std::ranges::count(Words(line), name) > 0;
      EXPECT_TRUE(named) << ScreenName(id) << ": " << name << " is not named by " << line;
    }
    EXPECT_EQ(MapKey(id, 'b') == Action::kNextBench, id == ScreenId::kCollect);
  }
  EXPECT_NE(Text(HelpOverlay(ScreenId::kCollect, nullptr)).find("\nb/X/P "), std::string::npos);
}

TEST(Help, OverlaySaysWhyAKeyDoesNothingNow) {
  TrainScreen t;
  StationSnapshot s = Idle();
  s.train.running = true;
  const std::string overlay =
      Text(HelpOverlay(ScreenId::kTrain, [&](Action a) { return t.Refusal(a, s); }));
  EXPECT_NE(overlay.find("now: training running: c cancels"), std::string::npos) << overlay;
}

// Reasons once ran past the 80th column and were cut ("now: the last tri").
TEST(Help, OverlayLinesFitEightyColumnsWithTheirReasons) {
  TrialsScreen trials;
  CollectScreen collect;
  StationSnapshot s = Idle();
  for (bool stopped : {false, true}) {
    s.estopped = stopped;
    for (const auto& [id, refusal] :
         {std::pair<ScreenId, RefusalFn>{ScreenId::kTrials,
                                         [&](Action a) { return trials.Refusal(a, s); }},
          std::pair<ScreenId, RefusalFn>{ScreenId::kCollect,
                                         [&](Action a) { return collect.Refusal(a, s); }}}) {
      const std::vector<Line> overlay = HelpOverlay(id, refusal);
      for (const Line& l : overlay) EXPECT_LE(DisplayWidth(l.Text()), kMinCols) << l.Text();
      EXPECT_LE(overlay.size(), 21u) << ScreenName(id) << "\n" << Text(overlay);  // fits 80x24
    }
  }
}

TEST(KeyLine, EveryCollectKeyFitsTwoRowsOf80Columns) {
  CollectScreen c;
  for (RigJob job : {RigJob::kIdle, RigJob::kRecording}) {
    StationSnapshot s = Idle();
    s.job = job;
    const std::vector<Line> lines = KeyLines(
        ScreenId::kCollect, 80, 2, [&](Action a) { return c.Refusal(a, s); }, false);
    ASSERT_LE(lines.size(), 2u);
    const std::string text = Text(lines);
    for (const char* item :
         {"SPC:STOP", "r:record", "Enter:keep", "d:redo", "e:expert", "n:side", "p:offset",
          "\u2190\u2192:base", "\u2191\u2193:wrist", "PgUp/Dn:shoulder", "Home/End:elbow",
          ",.:rotate", "c/o:grip", "x:halt", "h:home", "?:help", "q:quit"}) {
      EXPECT_NE(text.find(item), std::string::npos) << item << " missing:\n" << text;
    }
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_LE(DisplayWidth(lines[0].Text()), 80) << lines[0].Text();
    EXPECT_LE(DisplayWidth(lines[1].Text()), 79) << lines[1].Text();
  }
}

TEST(KeyLine, WhatActsNowComesFirstAndRefusedKeysAreDimmed) {
  CollectScreen c;
  StationSnapshot s = Idle();
  s.job = RigJob::kRecording;
  const auto refusal = [&](Action a) { return c.Refusal(a, s); };
  const std::vector<Line> rec = KeyLines(ScreenId::kCollect, 200, 2, refusal, false);
  ASSERT_EQ(rec.size(), 1u);
  const std::string t = rec[0].Text();
  EXPECT_EQ(t.rfind("SPC:STOP", 0), 0u) << t;
  EXPECT_LT(t.find("Enter:keep"), t.find("r:record")) << t;  // r is refused while recording
  for (const Span& sp : rec[0].spans) {
    if (sp.text == "r:record") {
      EXPECT_EQ(sp.style, Style::kDim);
    }
    if (sp.text == "Enter:keep") {
      EXPECT_EQ(sp.style, Style::kNormal);
    }
  }
  // R shows only under a latched stop, right after the stop key.
  EXPECT_EQ(t.find("R:release"), std::string::npos);
  s.estopped = true;
  const std::string latched = KeyLines(ScreenId::kCollect, 200, 1, refusal, true)[0].Text();
  EXPECT_EQ(latched.rfind("SPC:STOP R:release", 0), 0u) << latched;
}

TEST(Refusal, EveryRefusedKeySaysWhy) {
  StationSnapshot s = Idle();
  TrainScreen train;
  s.train.running = true;
  EXPECT_EQ(Why(train, Action::kStart, s), "training running: c cancels");
  EXPECT_EQ(Why(train, Action::kValueUp, s), "training running: c cancels");
  s.train.running = false;
  EXPECT_EQ(Why(train, Action::kCancel, s), "no training running: Enter starts one");

  TrialsScreen trials;
  StationSnapshot none = Idle();
  none.models.clear();
  EXPECT_EQ(Why(trials, Action::kStart, none), "no model yet: train one on screen 3");
  EXPECT_EQ(Why(trials, Action::kScoreSuccess, s), "y/n scores hardware trials only");
  EXPECT_EQ(Why(trials, Action::kCancel, s), "no trial running: Enter starts one");

  CollectScreen collect;
  EXPECT_EQ(Why(collect, Action::kStopKeep, s), "not recording: r starts a demo");
  EXPECT_EQ(Why(collect, Action::kBaseLeft, s), "not recording: r starts a demo");
  s.sim = false;
  EXPECT_EQ(Why(collect, Action::kExpertDemo, s), "e needs the simulator: r records here");
  s.job = RigJob::kRecording;
  EXPECT_EQ(Why(collect, Action::kNextPlacement, s),
            "recording: the placement changes after Enter or d");
  EXPECT_EQ(Why(collect, Action::kRecord, s), "recording: Enter keeps, d discards (screen 2)");
  StationScreen station;
  EXPECT_EQ(Why(station, Action::kHome, s), "recording: Enter keeps, d discards (screen 2)");
  s.job = RigJob::kIdle;
  s.estopped = true;  // the stop's refusal stays first
  EXPECT_EQ(Why(collect, Action::kRecord, s), kEstopRefusal);
}

TEST(Quit, AsksUnderTrainingAndRecordingSayingWhatIsKept) {
  StationSnapshot s = Idle();
  std::vector<Command> out;
  EXPECT_EQ(HandleGlobal(Action::kQuit, ScreenId::kCollect, s, out)->kind, KeyResult::kClosed);
  s.train.running = true;
  EXPECT_EQ(HandleGlobal(Action::kQuit, ScreenId::kTrain, s, out)->kind, KeyResult::kChanged);
  ASSERT_NE(Find<cmd::Ask>(out), nullptr);
  EXPECT_EQ(Find<cmd::Ask>(out)->question.text, "training runs: quit and lose it? y/n");
  out.clear();
  s.train.running = false;
  s.job = RigJob::kRecording;
  s.ticks = 37;
  EXPECT_EQ(HandleGlobal(Action::kQuit, ScreenId::kStation, s, out)->kind, KeyResult::kChanged);
  ASSERT_NE(Find<cmd::Ask>(out), nullptr);
  EXPECT_EQ(Find<cmd::Ask>(out)->question.text,
            "recording: quit and keep 37 frames as cut short? y/n");
}

TEST(Help, QuestionMarkOpensTheOverlayAndAnyKeyClosesIt) {
  const std::filesystem::path db =
      std::filesystem::temp_directory_path() / ("bc-help-" + std::to_string(::getpid()) + ".db");
  std::filesystem::remove(db);
  {
    ConsoleOptions o;
    o.db_path = db.string();
    ConsoleApp app(std::move(o));
    EXPECT_TRUE(app.HandleKey('2'));
    EXPECT_TRUE(app.HandleKey('?'));
    EXPECT_TRUE(app.help_open());
    EXPECT_NE(app.Draw().Text().find("Keys of Collect"), std::string::npos) << app.Draw().Text();
    EXPECT_TRUE(app.Draw().images.empty());
    EXPECT_EQ(app.KeyLine(80, 2).front().Text(), "any key closes help");
    EXPECT_TRUE(app.HandleKey('q'));  // closes help, does not quit
    EXPECT_FALSE(app.help_open());
    EXPECT_EQ(app.screen(), ScreenId::kCollect);
    EXPECT_TRUE(app.HandleKey(kKeyF1));
    EXPECT_TRUE(app.help_open());
    app.HandleKey('x');
    EXPECT_TRUE(app.HandleKey('?'));
    // Ctrl-C is the quit key even over help (it only closed help): nothing
    // runs, so it quits at once, as on the screen.
    EXPECT_FALSE(app.HandleKey(kKeyCtrlC));
    EXPECT_FALSE(app.quit_forced());
    EXPECT_FALSE(app.help_open());
    app.Shutdown();
  }
  std::filesystem::remove(db);
}

TEST(Terminal, TooSmallBelow80x24) {
  EXPECT_EQ(TooSmallMessage(80, 24), "");
  EXPECT_EQ(TooSmallMessage(200, 60), "");
  EXPECT_EQ(TooSmallMessage(50, 12), "terminal too small (need 80x24, have 50x12)");
  EXPECT_EQ(TooSmallMessage(100, 23), "terminal too small (need 80x24, have 100x23)");
}

}  // namespace
}  // namespace bc::app::console
