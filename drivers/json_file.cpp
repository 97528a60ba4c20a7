#include "drivers/json_file.hpp"

#include <fstream>
#include <nlohmann/json.hpp>

namespace bc {

std::string ReadJsonFile(const std::string& path, nlohmann::json& out) {
  std::ifstream in(path);
  if (!in) return "cannot be opened";
  try {
    out = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    return std::string("not valid JSON (") + e.what() + ")";
  }
  return "";
}

}  // namespace bc
