#include "engine/nn/json_reader.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace bc::nn {
namespace {

TEST(NnJsonReader, ParsesNestedValues) {
  const JsonValue v = ParseJson(R"( {"a": [1, -2.5e1, true, null], "b": {"c": "x\"\u00e9"}} )");
  ASSERT_EQ(v.kind, JsonValue::Kind::kObject);
  EXPECT_EQ(v.Find("a")->array[1].number, -25.0);
  EXPECT_TRUE(v.Find("a")->array[2].boolean);
  EXPECT_EQ(v.Find("b")->Find("c")->string, "x\"\xc3\xa9");
  EXPECT_EQ(ParseJson(JsonQuote("a\"b\\\n")).string, "a\"b\\\n");
}

TEST(NnJsonReader, RejectsWhatStrictJsonRejects) {
  for (const char* bad : {"{", "[1,]", "{\"a\":1,}", "01", "{\"a\":1} x", "\"\x01\"",
                          "{\"a\":1,\"a\":2}", "'a'", "[1 2]", "nul"}) {
    EXPECT_THROW(ParseJson(bad), std::runtime_error) << bad;
  }
}

}  // namespace
}  // namespace bc::nn
