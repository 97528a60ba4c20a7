#pragma once
// Status values for the 10 Hz loops (STYLE.md habit 4): a driver fault inside a
// loop is a value that stops the arm and is recorded, never an exception that
// unwinds past the loop. Setup and I/O outside the loops throw instead.
#include <string>
#include <utility>

namespace bc {

class Status {
 public:
  Status() = default;  ///< ok
  static Status Ok() { return {}; }
  static Status Fault(std::string what) { return Status(std::move(what)); }

  bool ok() const { return !fault_; }
  explicit operator bool() const { return ok(); }
  const std::string& what() const { return what_; }

 private:
  explicit Status(std::string what) : fault_(true), what_(std::move(what)) {}
  bool fault_ = false;
  std::string what_;
};

}  // namespace bc
