#include "app/console/curses_ui.hpp"

#include <curses.h>
#include <langinfo.h>

#include <chrono>
#include <clocale>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <cwchar>
#include <string>
#include <vector>

#include "app/console/frame_view.hpp"
#include "app/console/screens/screen_text.hpp"

namespace bc::app::console {
namespace {

// A signal handler can only reach a flag with static storage; these are the
// one piece of shared state here, and only ever set by the handlers.
volatile std::sig_atomic_t g_stop_signal = 0;  // SIGTERM, SIGHUP: close now
volatile std::sig_atomic_t g_interrupts = 0;   // Ctrl-C (SIGINT): a key, asked like q

void OnSignal(int sig) {
  if (sig == SIGINT) {
    g_interrupts = g_interrupts + 1;
  } else {
    g_stop_signal = sig;
  }
}

enum class ColourMode { kMono, kXterm256, kDirect };

constexpr int kPairGood = 1, kPairBad = 2, kPairWarn = 3, kPairHeading = 4, kPairStop = 5;
constexpr int kFirstImagePair = 16;

constexpr int kKeyRows = 2;  // the key line wraps onto two rows

constexpr Key TranslateFailed = static_cast<Key>(0);

int Translate(int ch) {
  switch (ch) {
    case KEY_UP:
      return kKeyUp;
    case KEY_DOWN:
      return kKeyDown;
    case KEY_LEFT:
      return kKeyLeft;
    case KEY_RIGHT:
      return kKeyRight;
    case KEY_PPAGE:
      return kKeyPageUp;
    case KEY_NPAGE:
      return kKeyPageDown;
    case KEY_HOME:
      return kKeyHome;
    case KEY_END:
      return kKeyEnd;
    case KEY_ENTER:
    case '\n':
    case '\r':
      return kKeyEnter;
    case '\t':
      return kKeyTab;
    case KEY_BTAB:
      return kKeyBackTab;
    case 3:
      return kKeyCtrlC;
    case KEY_F(1):
      return kKeyF1;
    default:
      return ch >= 32 && ch < 127 ? ch : TranslateFailed;
  }
}

std::wstring Widen(const std::string& s) {
  std::wstring w(s.size() + 1, L'\0');
  const std::size_t n = std::mbstowcs(w.data(), s.c_str(), w.size());
  if (n == static_cast<std::size_t>(-1)) return std::wstring(s.begin(), s.end());
  w.resize(n);
  return w;
}

attr_t StyleAttr(Style s, bool colour) {
  const auto pair = [&](int p) { return colour ? COLOR_PAIR(p) : A_NORMAL; };
  switch (s) {
    case Style::kNormal:
      return A_NORMAL;
    case Style::kDim:
      return A_DIM;
    case Style::kBold:
      return A_BOLD;
    case Style::kGood:
      return pair(kPairGood) | A_BOLD;
    case Style::kBad:
      return pair(kPairBad) | A_BOLD;
    case Style::kWarn:
      return pair(kPairWarn) | A_BOLD;
    case Style::kSelected:
      return A_REVERSE;
    case Style::kHeading:
      return pair(kPairHeading) | A_BOLD;
  }
  return A_NORMAL;
}

/// COLORTERM=truecolor|24bit says the terminal takes 24-bit SGR colours even
/// when its TERM entry (xterm-256color, tmux-256color) does not say so; ncurses
/// only draws direct colour through a terminfo entry that has it, so open the
/// screen with the matching "-direct" entry when one is installed (Debian's
/// ncurses-term). Returns null when none applies: then initscr() as usual.
SCREEN* OpenDirectColourScreen() {
  const char* ct = std::getenv("COLORTERM");
  const char* term = std::getenv("TERM");
  if (ct == nullptr || term == nullptr) return nullptr;
  const std::string wants(ct), type(term);
  if ((wants != "truecolor" && wants != "24bit") || type.find("direct") != std::string::npos) {
    return nullptr;
  }
  const std::string family = type.substr(0, type.find('-'));
  for (const std::string& candidate : {family + "-direct", std::string("xterm-direct")}) {
    if (SCREEN* screen = newterm(candidate.c_str(), stdout, stdin)) return screen;
  }
  return nullptr;
}

class Terminal {
 public:
  Terminal() {
    std::setlocale(LC_ALL, "");
    // The console draws UTF-8 (arrows, half blocks, braille). Under a
    // non-UTF-8 locale (LANG unset: "C") every such character would take
    // one column per byte and cut the line; take C.UTF-8's character set.
    if (std::strcmp(nl_langinfo(CODESET), "UTF-8") != 0) std::setlocale(LC_CTYPE, "C.UTF-8");
    term_screen_ = OpenDirectColourScreen();
    if (term_screen_ != nullptr) {
      set_term(term_screen_);
    } else {
      initscr();
    }
    cbreak();
    noecho();
    nonl();
    keypad(stdscr, TRUE);
    curs_set(0);
    set_escdelay(25);
    if (has_colors()) {
      start_color();
      use_default_colors();
      init_pair(kPairGood, COLOR_GREEN, -1);
      init_pair(kPairBad, COLOR_RED, -1);
      init_pair(kPairWarn, COLOR_YELLOW, -1);
      init_pair(kPairHeading, COLOR_CYAN, -1);
      init_pair(kPairStop, COLOR_WHITE, COLOR_RED);
      if (COLORS >= (1 << 24)) {
        mode_ = ColourMode::kDirect;
      } else if (COLORS >= 256) {
        mode_ = ColourMode::kXterm256;
      }
    }
    const int pairs = COLOR_PAIRS - kFirstImagePair;
    if (mode_ != ColourMode::kMono && pairs < 64) mode_ = ColourMode::kMono;
    cache_ = std::make_unique<PairCache>(kFirstImagePair, std::max(1, pairs));
  }
  ~Terminal() {
    DropWindows();
    endwin();
    if (term_screen_ != nullptr) delscreen(term_screen_);
  }

  std::string ModeName() const {
    switch (mode_) {
      case ColourMode::kDirect:
        return "truecolour";
      case ColourMode::kXterm256: {
        const char* ct = std::getenv("COLORTERM");
        const bool wants =
            ct != nullptr && (std::string(ct) == "truecolor" || std::string(ct) == "24bit");
        return wants ? "256-colour (TERM lacks direct colour; try TERM=xterm-direct)"
                     : "256-colour";
      }
      case ColourMode::kMono:
        return "monochrome (shaded characters)";
    }
    return "";
  }

  void Draw(const ConsoleApp& app, bool force) {
    const int rows = LINES, cols = COLS;
    if (!TooSmallMessage(cols, rows).empty()) {
      DrawTooSmall(app);
      return;
    }
    const View view = app.Draw();
    // The key rows, or the modal line of an open question: as many rows as
    // it needs, so a question is always shown whole.
    const std::vector<Line> keys = app.KeyLine(cols, kKeyRows);
    const int key_rows = std::max(kKeyRows, static_cast<int>(keys.size()));
    const int body = rows - 1 - key_rows;
    const auto [count, side] = PanelLayout(view.images, cols, body);
    if (force || too_small_ || rows != rows_ || cols != cols_ || count != count_ || side != side_ ||
        key_rows != key_rows_ || app.screen() != screen_) {
      too_small_ = false;
      key_rows_ = key_rows;
      Layout(rows, cols, count, side);
      screen_ = app.screen();
      versions_.assign(count, ~0ull);
      erase();
      wnoutrefresh(stdscr);
    }
    DrawTabs(app);
    DrawText(view);
    const int generation = cache_->generation();
    for (int i = 0; i < count_; ++i) {
      const ImagePanel& p = view.images[i];
      if (p.version == versions_[i] && generation == generation_) continue;
      DrawImage(images_[i], p);
      versions_[i] = p.version;
    }
    if (cache_->generation() != generation_) {
      generation_ = cache_->generation();
      versions_.assign(count_, ~0ull);  // pairs were reused: redraw next tick
    }
    DrawHelp(keys);
    doupdate();
  }

 private:
  void DropWindows() {
    if (text_ != nullptr) delwin(text_);
    text_ = nullptr;
    for (WINDOW* w : images_) delwin(w);
    images_.clear();
  }

  void Layout(int rows, int cols, int count, int side) {
    DropWindows();
    rows_ = rows;
    cols_ = cols;
    count_ = count;
    side_ = side;
    const int body = std::max(1, rows - 1 - key_rows_);
    const int image_cols = count > 0 ? count * side + (count - 1) : 0;
    const int text_cols = std::max(1, cols - image_cols - (count > 0 ? 1 : 0));
    text_ = newwin(body, text_cols, 1, 0);
    for (int i = 0; i < count; ++i) {
      images_.push_back(newwin(side / 2 + 1, side, 1, text_cols + 1 + i * (side + 1)));
    }
  }

  void DrawTabs(const ConsoleApp& app) {
    move(0, 0);
    clrtoeol();
    if (app.snapshot().estopped) {  // the whole header, red: what the arm did
      std::string banner = EstopBanner(app.snapshot(), COLS);
      banner.resize(std::max(0, COLS), ' ');
      const attr_t a = (mode_ != ColourMode::kMono ? COLOR_PAIR(kPairStop) : A_REVERSE) | A_BOLD;
      attron(a);
      addnstr(banner.c_str(), COLS);
      attroff(a);
      wnoutrefresh(stdscr);
      return;
    }
    for (int i = 0; i < kScreenCount; ++i) {
      const auto id = static_cast<ScreenId>(i);
      const std::string tab = " " + std::to_string(i + 1) + " " + std::string(ScreenName(id)) + " ";
      const attr_t a = id == app.screen() ? A_REVERSE | A_BOLD : A_NORMAL;
      attron(a);
      addnstr(tab.c_str(), std::max(0, COLS - getcurx(stdscr)));
      attroff(a);
    }
    const StationSnapshot& s = app.snapshot();
    std::string right = s.sim ? "sim" : "hardware";
    right += " | " + (s.job == RigJob::kIdle ? std::string("idle") : JobText(s));
    if (s.train.running) right += " | training";
    const int x = COLS - static_cast<int>(right.size()) - 1;
    if (x > getcurx(stdscr)) {
      const attr_t a = A_BOLD;
      attron(a);
      mvaddstr(0, x, right.c_str());
      attroff(a);
    }
    wnoutrefresh(stdscr);
  }

  void DrawText(const View& view) {
    werase(text_);
    const int h = getmaxy(text_), w = getmaxx(text_);
    // Lines wider than the text column wrap (the panels beside it keep their
    // size). The pinned lines (the stop, a fault, the notice) are never
    // pushed off: the screen's own text is cut to leave them room.
    std::vector<Line> text, pinned_rows;
    for (const Line& l : view.lines) {
      for (Line& r : WrapLine(l, w)) text.push_back(std::move(r));
    }
    for (const Line& l : view.pinned) {
      for (Line& r : WrapLine(l, w)) pinned_rows.push_back(std::move(r));
    }
    const int pinned = std::min(h, static_cast<int>(pinned_rows.size()));
    const int room = h - pinned;
    std::vector<const Line*> shown;
    for (const Line& line : text) {
      if (static_cast<int>(shown.size()) >= room) break;
      shown.push_back(&line);
    }
    for (int i = 0; i < pinned; ++i) shown.push_back(&pinned_rows[i]);
    int y = 0;
    for (const Line* lp : shown) {
      const Line& line = *lp;
      if (y >= h) break;
      int x = 0;
      for (const Span& sp : line.spans) {
        if (x >= w) break;
        const std::wstring t = Widen(sp.text);
        const int n = std::min(static_cast<int>(t.size()), w - x);
        const attr_t a = StyleAttr(sp.style, mode_ != ColourMode::kMono);
        wattron(text_, a);
        mvwaddnwstr(text_, y, x, t.c_str(), n);
        wattroff(text_, a);
        x += n;
      }
      ++y;
    }
    wnoutrefresh(text_);
  }

  int Colour(Rgb c) const {
    return mode_ == ColourMode::kDirect ? DirectColour(c) : NearestXterm256(c);
  }

  void DrawImage(WINDOW* win, const ImagePanel& panel) {
    werase(win);
    const int side = getmaxx(win), rows = getmaxy(win) - 1;
    const std::wstring caption = Widen(panel.caption);
    wattron(win, A_DIM);
    mvwaddnwstr(win, 0, 0, caption.c_str(), std::min(side, static_cast<int>(caption.size())));
    wattroff(win, A_DIM);
    if (!panel.frame) {
      mvwaddnstr(win, 1 + rows / 2, std::max(0, side / 2 - 5), "(no frame)", side);
      wnoutrefresh(win);
      return;
    }
    std::vector<HalfBlock> cells = SampleFrame(*panel.frame, side, rows);
    if (panel.crosshair) MarkCrosshair(cells, side, rows);
    static constexpr const char kShades[] = " .:-=+*#%@";
    for (int r = 0; r < rows; ++r) {
      wmove(win, 1 + r, 0);
      for (int c = 0; c < side; ++c) {
        const HalfBlock& hb = cells[r * side + c];
        if (mode_ == ColourMode::kMono) {
          const int lum =
              (hb.upper.r + hb.upper.g + hb.upper.b + hb.lower.r + hb.lower.g + hb.lower.b) / 6;
          waddch(win, static_cast<chtype>(kShades[lum * 9 / 255]));
          continue;
        }
        const int fg = Colour(hb.upper), bg = Colour(hb.lower);
        const PairCache::Slot slot = cache_->Get(fg, bg);
        if (slot.fresh) init_extended_pair(slot.pair, fg, bg);
        cchar_t cc;
        int pair = slot.pair;
        setcchar(&cc, L"\u2580", A_NORMAL, 0, &pair);
        wadd_wch(win, &cc);
      }
    }
    wnoutrefresh(win);
  }

  /// The key line (wrapped whole items, keys.hpp KeyLines) or the modal line.
  void DrawHelp(const std::vector<Line>& lines) {
    // The last cell of the screen is left alone: writing it would scroll.
    const int rows = key_rows_;
    for (int r = 0; r < rows; ++r) {
      const int y = LINES - rows + r;
      move(y, 0);
      clrtoeol();
      if (r >= static_cast<int>(lines.size())) continue;
      int x = 0;
      for (const Span& sp : lines[r].spans) {
        const std::wstring t = Widen(sp.text);
        const int n = std::min(static_cast<int>(t.size()), COLS - (r + 1 == rows) - x);
        if (n <= 0) break;
        const attr_t a = sp.style == Style::kDim ? A_DIM
                         : sp.style == Style::kWarn
                             ? StyleAttr(Style::kWarn, mode_ != ColourMode::kMono)
                             : A_REVERSE;
        attron(a);
        mvaddnwstr(y, x, t.c_str(), n);
        attroff(a);
        x += n;
      }
    }
    wnoutrefresh(stdscr);
  }

  /// Below 80x24: the stop's state first, then the quit question if open,
  /// the size and what acts (ConsoleApp::TooSmallView), top-down from the
  /// middle up as far as needed, the stop never cut.
  void DrawTooSmall(const ConsoleApp& app) {
    if (!too_small_) DropWindows();
    too_small_ = true;
    erase();
    const std::vector<Line> lines = app.TooSmallView(std::max(1, COLS - 1));
    const int n = static_cast<int>(lines.size());
    int y = std::max(0, std::min(LINES / 2 - n / 2, LINES - n));
    for (const Line& l : lines) {
      if (y >= LINES) break;
      const std::wstring w = Widen(l.Text());
      const int len = std::min(static_cast<int>(w.size()), std::max(0, COLS - 1));
      const int x = std::max(0, (COLS - len) / 2);
      const attr_t a =
          l.spans.empty() ? A_NORMAL : StyleAttr(l.spans.front().style, mode_ != ColourMode::kMono);
      attron(a);
      mvaddnwstr(y, x, w.c_str(), len);
      attroff(a);
      ++y;
    }
    wnoutrefresh(stdscr);
    doupdate();
  }

  ColourMode mode_ = ColourMode::kMono;
  std::unique_ptr<PairCache> cache_;
  int generation_ = 0;
  WINDOW* text_ = nullptr;
  std::vector<WINDOW*> images_;
  std::vector<std::uint64_t> versions_;
  int rows_ = -1, cols_ = -1, count_ = -1, side_ = -1;
  int key_rows_ = kKeyRows;
  ScreenId screen_ = ScreenId::kStation;
  bool too_small_ = false;
  SCREEN* term_screen_ = nullptr;  ///< owned when opened with newterm (direct colour)
};

}  // namespace

int RunCursesConsole(ConsoleApp& app) {
  g_stop_signal = 0;
  g_interrupts = 0;
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {
  }, old_term{}, old_hup{};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  sigaction(SIGHUP, &sa, &old_hup);
  {
    Terminal term;
    app.set_colour_mode(term.ModeName());
    using SteadyClock = std::chrono::steady_clock;
    const auto period = std::chrono::milliseconds(100);
    auto next_tick = SteadyClock::now();
    bool resized = true;
    std::sig_atomic_t interrupts_seen = 0;
    const auto answer = [&](int key) {  // a key, then the screen answers it at once
      app.SetTerminalSize(COLS, LINES);
      if (!app.HandleKey(key)) return false;
      if (app.TakeTypeaheadDrop()) flushinp();
      app.Refresh();
      term.Draw(app, false);  // answer a key at once, not at the next tick
      return true;
    };
    while (true) {
      if (g_stop_signal != 0) break;          // closed (SIGTERM, SIGHUP)?
      if (g_interrupts != interrupts_seen) {  // Ctrl-C: the quit key, asked like q
        interrupts_seen = g_interrupts;
        if (!answer(kKeyCtrlC)) break;
        continue;
      }
      if (resized) {  // resized?
        app.SetTerminalSize(COLS, LINES);
        app.Refresh();
        term.Draw(app, true);
        resized = false;
        next_tick = SteadyClock::now() + period;
        continue;
      }
      const auto now = SteadyClock::now();
      if (now >= next_tick) {  // tick due?
        app.Refresh();
        term.Draw(app, false);
        next_tick += period;
        if (next_tick < now) next_tick = now + period;
        continue;
      }
      const auto wait =  // else poll input
          std::chrono::duration_cast<std::chrono::milliseconds>(next_tick - now).count();
      timeout(static_cast<int>(std::max<long long>(1, wait)));
      const int ch = getch();
      if (ch == ERR) continue;
      if (ch == KEY_RESIZE) {
        resized = true;
        continue;
      }
      const int key = Translate(ch);
      if (key == TranslateFailed) continue;
      if (!answer(key)) break;
    }
  }  // endwin before the workers are joined: the terminal is back even if a join is slow
  if (!app.quit_note().empty()) {
    std::fprintf(stderr, "bcstation: quit%s: %s\n", app.quit_forced() ? " (forced by Ctrl-C)" : "",
                 app.quit_note().c_str());
  }
  app.Shutdown();
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  sigaction(SIGHUP, &old_hup, nullptr);
  return app.quit_forced() ? 130 : 0;  // 128 + SIGINT: interrupted
}

}  // namespace bc::app::console
