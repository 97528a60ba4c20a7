#pragma once
// The terminal: the only code that calls ncurses. Runs the console's main
// loop until the operator quits, Ctrl-C, SIGTERM or a closed terminal
// (SIGHUP), and always leaves the terminal as it found it (endwin).
#include "app/console/console_app.hpp"

namespace bc::app::console {

/// Takes over the terminal; returns when the console closes: the exit status
/// (130 after a quit forced by Ctrl-C, else 0). Not reentrant.
int RunCursesConsole(ConsoleApp& app);

}  // namespace bc::app::console
