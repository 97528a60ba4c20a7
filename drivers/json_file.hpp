#pragma once
// Reading a driver's JSON file (calibration, gamepad mapping) with one-line errors.
#include <nlohmann/json_fwd.hpp>
#include <string>

namespace bc {

/// Parses the JSON file at `path` into `out`. Returns "" on success, else a
/// one-line problem ("cannot be opened", "not valid JSON (...)") for the caller
/// to prefix with the file and its kind.
std::string ReadJsonFile(const std::string& path, nlohmann::json& out);

}  // namespace bc
