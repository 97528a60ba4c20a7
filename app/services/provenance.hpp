#pragma once
// What every stored record carries to say where it came from: the code's
// version, and the per-item seeds drawn from a command's one base seed.
#include <cstdint>
#include <string>

namespace bc::app {

/// Independent per-item seeds from one base seed (splitmix64).
std::uint64_t DeriveSeed(std::uint64_t base, std::uint64_t index);

/// Code version stored with models and trials.
std::string CodeVersion();
/// The station's release version ("0.9.0"), without the commit.
std::string StationVersion();

}  // namespace bc::app
