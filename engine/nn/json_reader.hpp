#pragma once
// A small strict JSON reader (RFC 8259) for file headers the engine parses
// itself (safetensors). Engine code is Eigen + std only, so no JSON library.
// Rejects trailing garbage, unescaped control characters, duplicate keys,
// leading zeros and depth > 64; errors name the byte offset.
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bc::nn {

struct JsonValue {
  enum class Kind { kNull, kBool, kNumber, kString, kArray, kObject };
  Kind kind = Kind::kNull;
  bool boolean = false;
  double number = 0.0;
  std::string string;
  std::vector<JsonValue> array;
  std::vector<std::pair<std::string, JsonValue>> object;  ///< in file order

  /// The member named `key` of an object, or nullptr.
  const JsonValue* Find(std::string_view key) const;
};

/// Parses one JSON document; trailing whitespace is allowed. Throws
/// std::runtime_error("JSON: <problem> at byte N").
JsonValue ParseJson(std::string_view text);

/// `s` as a JSON string literal, quotes included.
std::string JsonQuote(std::string_view s);

}  // namespace bc::nn
