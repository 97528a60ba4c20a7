#pragma once
// The one exception type of the store: setup, I/O and SQL failures.
#include <stdexcept>
#include <string>

namespace bc::db {

/// A store failure. what() is one line, "<file>: <problem>", fit to print
/// after "bcstation: ".
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace bc::db
