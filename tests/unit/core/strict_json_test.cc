#include "core/strict_json.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace kickoff {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

TEST(StrictJsonTest, ParsesNestedDocuments) {
  Result<json> r = ParseStrictJson(R"({"a": [1, {"b": null}, "x"], "c": {"d": 2.5}})", "t");
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(*r, json::parse(R"({"a": [1, {"b": null}, "x"], "c": {"d": 2.5}})"));
}

TEST(StrictJsonTest, DuplicateKeyNamesItsPointer) {
  Result<json> r = ParseStrictJson(R"({"a": [0, {"x/y": 1, "x/y": 2}]})", "t.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), "t.json: /a/1/x~1y: duplicate key");
}

TEST(StrictJsonTest, SameKeyInSiblingObjectsIsFine) {
  EXPECT_TRUE(ParseStrictJson(R"([{"a": 1}, {"a": 2}])", "t").ok());
}

TEST(StrictJsonTest, TrailingGarbageIsAnError) {
  Result<json> r = ParseStrictJson("{} x", "t.json");
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status().message(), HasSubstr("t.json: parse error at line 1, column 4"));
}

TEST(StrictJsonTest, NestingIsBoundedAndTheErrorNamesWhereItWasPassed) {
  std::string ok(kMaxJsonDepth, '[');
  ok += std::string(kMaxJsonDepth, ']');
  EXPECT_TRUE(ParseStrictJson(ok, "body").ok());
  // 40,000 levels: refused at once, at level 65, in time and memory linear in the text.
  std::string deep = "{\"a\": ";
  deep += std::string(40'000, '[');
  deep += std::string(40'000, ']') + "}";
  Result<nlohmann::json> r = ParseStrictJson(deep, "body");
  ASSERT_FALSE(r.ok());
  std::string pointer = "/a";
  for (size_t i = 1; i < kMaxJsonDepth; ++i) {
    pointer += "/0";
  }
  EXPECT_EQ(r.status().message(), "body: " + pointer + ": nested deeper than 64 levels");
}

TEST(StrictJsonTest, ANumberBeyondADoubleNamesItsPointer) {
  // Issue 37: "number overflow parsing '1e400'" said neither where nor which file.
  Result<json> r = ParseStrictJson(R"({"sequential": {"elo0": 0, "elo1": 1e400}})", "spec.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(),
            "spec.json: /sequential/elo1: number overflow parsing '1e400' (beyond the range of a "
            "double)");
  r = ParseStrictJson(R"({"a": [1, -2e308, 3]})", "t.json");
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status().message(), HasSubstr("t.json: /a/1: number overflow parsing '-2e308'"));
  r = ParseStrictJson("1e999", "body");
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status().message(), HasSubstr("body: /: number overflow"));
  // The largest doubles and the smallest still read.
  EXPECT_TRUE(ParseStrictJson(R"([1.7976931348623157e308, 4.9e-324, 1e-400])", "t").ok());
}

TEST(StrictJsonTest, PointerEscaping) {
  EXPECT_EQ(JsonPointerAppend("/a", "b~c/d"), "/a/b~0c~1d");
  EXPECT_EQ(JsonPointerAppend("", size_t{3}), "/3");
}

TEST(ObjectReaderTest, ReportsTypesMissingAndUnknown) {
  json j = json::parse(R"({"s": 1, "b": "x", "n": true, "extra": 0, "list": ["a", 2]})");
  Diagnostics d("f");
  ObjectReader r(j, "/o", d);
  std::string s;
  bool b;
  int64_t n;
  std::vector<std::string> list;
  EXPECT_FALSE(r.String("s", &s, true));
  EXPECT_FALSE(r.Bool("b", &b, true));
  EXPECT_FALSE(r.Int("n", &n, true));
  EXPECT_FALSE(r.String("missing", &s, true));
  EXPECT_FALSE(r.String("optional", &s, false));
  EXPECT_FALSE(r.StringArray("list", &list, true));
  r.Finish();
  EXPECT_THAT(d.errors(), ::testing::ElementsAre("f: /o/s: must be a string, not integer",
                                                 "f: /o/b: must be true or false, not string",
                                                 "f: /o/n: must be an integer, not boolean",
                                                 "f: /o: missing key \"missing\"",
                                                 "f: /o/list/1: must be a string, not integer",
                                                 "f: /o/extra: unknown key"));
}

}  // namespace
}  // namespace kickoff
