#pragma once
// The one error a user can fix, from any room of app/: the command line prints
// it as one line "bcstation: <what>" and exits 1; the console shows it as a
// notice.
#include <stdexcept>

namespace bc::app {

struct CliError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace bc::app
