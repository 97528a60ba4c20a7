#include "app/services/provenance.hpp"

#include <bc_git_version.hpp>  // generated at every build (cmake/GitVersion.cmake)

namespace bc::app {

std::uint64_t DeriveSeed(std::uint64_t base, std::uint64_t index) {
  std::uint64_t z = base + 0x9E3779B97F4A7C15ull * (index + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::string CodeVersion() { return std::string(BCSTATION_VERSION) + "+" + BCSTATION_GIT_VERSION; }

std::string StationVersion() { return BCSTATION_VERSION; }

}  // namespace bc::app
