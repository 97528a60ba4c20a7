#pragma once
// Ctrl-C / SIGTERM / SIGHUP for long commands: the handler only sets a flag,
// which the loops poll (recorder stop, trainer cancel, trial abort).
#include <atomic>

namespace bc::app {

/// Installs the handler (idempotent) and returns the flag it sets.
const std::atomic<bool>& InstallInterruptFlag();

}  // namespace bc::app
