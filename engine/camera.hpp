#pragma once
#include <string>

#include "engine/status.hpp"
#include "engine/types.hpp"

namespace bc {

/// The wrist camera: the newest 64x64 RGB frame. Not thread-safe.
class Camera {
 public:
  virtual ~Camera() = default;
  virtual Status Grab(Frame& out) = 0;
  virtual std::string Describe() const = 0;
};

}  // namespace bc
