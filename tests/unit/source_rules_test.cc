// Rules over the product's sources that no compiler checks.
//
// JSON is read with the strict reader (core/strict_json.h: ObjectReader) or
// through the message types of core/messages.h, never with nlohmann's loose
// accessors: operator[] on a key (which on a const object reads out of
// bounds when the key is missing, and on another inserts it), at(), get<>()
// or value("key", default), which throw or guess. Only the strict readers
// themselves (core/strict_json.cc, core/messages*.cc, core/message_fields.h)
// use them. A line that
// must read JSON otherwise says why at its end: `// json: <why>` (JSON this
// process built, or a scalar whose type was checked on the line before).
//
// What counts as reading: `.get<`, `.value("`, `.at("`, and `["key"]` that is
// not assigned to (`x["k"] = v`, `x["a"]["b"] = v`) or appended to
// (`x["k"].push_back(...)`), which is how JSON is written. String literals
// and comments are ignored.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "tests/support/temp_dir.h"

namespace kickoff::testing {
namespace {

namespace fs = std::filesystem;

// The line without its string and character literals (their contents
// blanked) and without a // comment.
std::string Code(const std::string& line) {
  std::string out;
  char quote = 0;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quote != 0) {
      if (c == '\\' && i + 1 < line.size()) {
        out += "  ";
        ++i;
      } else if (c == quote) {
        out += c;
        quote = 0;
      } else {
        out += ' ';
      }
      continue;
    }
    if (c == '/' && i + 1 < line.size() && line[i + 1] == '/') {
      break;
    }
    if (c == '"' || c == '\'') {
      quote = c;
    }
    out += c;
  }
  return out;
}

// What a line does that the rule forbids ("" when nothing).
std::string LooseRead(const std::string& line) {
  static const std::regex get(R"(\.get<)");
  static const std::regex value(R"(\.value\(\s*")");
  static const std::regex at(R"(\.at\(\s*")");
  static const std::regex key(R"(\["[^"]*"\])");
  // After a key: more keys or indexes, then an assignment or an append.
  static const std::regex written(
      R"(^(\s*\[[^\]]*\])*\s*(=[^=]|\.(push_back|emplace_back|erase|update)\())");
  const std::string code = Code(line);
  if (std::regex_search(code, get)) {
    return ".get<>()";
  }
  if (std::regex_search(code, value)) {
    return ".value(\"key\", ...)";
  }
  if (std::regex_search(code, at)) {
    return ".at(\"key\")";
  }
  // Keys are blanked by Code(): match them on the line with its literals.
  for (std::sregex_iterator it(line.begin(), line.end(), key), end; it != end; ++it) {
    const size_t after = static_cast<size_t>(it->position() + it->length());
    if (Code(line.substr(0, after)).size() < after) {
      break;  // in a comment: Code() stops where it starts
    }
    const std::string before = Code(line.substr(0, static_cast<size_t>(it->position())));
    if (std::count(before.begin(), before.end(), '"') % 2 != 0) {
      continue;  // inside a string literal
    }
    if (!std::regex_search(line.substr(after), written)) {
      return "[\"key\"] read";
    }
  }
  return "";
}

TEST(SourceRulesTest, TheRuleSeesLooseReadsAndNotWrites) {
  EXPECT_EQ(LooseRead(R"x(  const int n = j["n"].get<int>();)x"), ".get<>()");
  EXPECT_EQ(LooseRead(R"x(  std::string s = j.value("name", "");)x"), ".value(\"key\", ...)");
  EXPECT_EQ(LooseRead(R"x(  auto x = j.at("k");)x"), ".at(\"key\")");
  EXPECT_EQ(LooseRead(R"x(  if (m["outcome"] == "completed") {)x"), "[\"key\"] read");
  EXPECT_EQ(LooseRead(R"x(  out << b["tasks"]["match"];)x"), "[\"key\"] read");
  EXPECT_EQ(LooseRead(R"x(  rep.provenance["worker"] = options_.name;)x"), "");
  EXPECT_EQ(LooseRead(R"x(  row["a"]["b"] = 3;)x"), "");
  EXPECT_EQ(LooseRead(R"x(  hashes[who].push_back(x); j["list"].push_back(1);)x"), "");
  EXPECT_EQ(LooseRead(R"x(  err << "use j[\"k\"] or .get<int>()";)x"), "");
  EXPECT_EQ(LooseRead(R"x(  f(x);  // j["k"].get<int>() is what not to do)x"), "");
  EXPECT_EQ(LooseRead(R"x(  std::optional<int> v = o.value_or(3);)x"), "");
}

TEST(SourceRulesTest, JsonIsReadWithTheStrictReaderEverywhere) {
  const std::vector<std::string> dirs = {"analysis",     "cli",     "client", "core",    "db",
                                         "orchestrator", "reports", "sim",    "trainer", "worker"};
  const std::vector<std::string> readers = {"core/strict_json.cc", "core/messages.cc",
                                            "core/messages_views.cc", "core/message_fields.h"};
  int files = 0;
  std::vector<std::string> found;
  for (const std::string& d : dirs) {
    for (const auto& e : fs::recursive_directory_iterator(SourcePath(d))) {
      const std::string ext = e.path().extension().string();
      if (!e.is_regular_file() || (ext != ".cc" && ext != ".h")) {
        continue;
      }
      const std::string rel = d + "/" + fs::relative(e.path(), SourcePath(d)).string();
      if (std::find(readers.begin(), readers.end(), rel) != readers.end()) {
        continue;
      }
      ++files;
      std::ifstream in(e.path());
      int n = 0;
      for (std::string line; std::getline(in, line);) {
        ++n;
        const std::string what = LooseRead(line);
        const size_t why = line.find("// json: ");
        if (!what.empty() && (why == std::string::npos || line.size() <= why + 9)) {
          found.push_back(rel + ":" + std::to_string(n) + ": " + what + ": " + line);
        }
      }
    }
  }
  EXPECT_GT(files, 50);  // the tree was found
  std::string all;
  for (const std::string& f : found) {
    all += f + "\n";
  }
  EXPECT_TRUE(found.empty()) << found.size()
                             << " loose JSON reads (use ObjectReader or a type of core/messages.h, "
                                "or say why with // json: ...):\n"
                             << all;
}

}  // namespace
}  // namespace kickoff::testing
