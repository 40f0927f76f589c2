// Rules over the product's sources that no compiler checks: the layers
// (below), how JSON is read, and that docs/ARCHITECTURE.md tells the truth
// about the tree (it shows Layers(), and every path it names exists).
//
// The layers: the one list of them is Layers() below (docs/ARCHITECTURE.md
// shows it, and a test here checks that it does). A folder's code includes,
// and its CMakeLists.txt links, only its own folder and the folders of lower
// layers; the folders of one layer do not use each other. sim/ and
// integrations/ stand apart (Apart()): they use the folders they list, and
// no layer uses them. tests/ and bench/ may use everything.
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
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "tests/support/temp_dir.h"

namespace kickoff::testing {
namespace {

namespace fs = std::filesystem;

// The layers, lowest first.
const std::vector<std::vector<std::string>>& Layers() {
  static const std::vector<std::vector<std::string>> layers = {
      {"core"},    {"db", "analysis"},         {"trainer", "client"},
      {"reports"}, {"worker", "orchestrator"}, {"cli"}};
  return layers;
}

// The folders outside the layers, with what each may use.
const std::map<std::string, std::vector<std::string>>& Apart() {
  static const std::map<std::string, std::vector<std::string>> apart = {
      {"sim", {"core", "analysis", "trainer"}},  // minisim-team's brain predicts as a team does
      {"integrations", {"trainer"}}};            // the librcsc kit: trainer/predict.h
  return apart;
}

// The layers as docs/ARCHITECTURE.md writes them: `core` < `db`, `analysis` < ...
std::string LayerLine() {
  std::string line;
  for (const auto& layer : Layers()) {
    line += line.empty() ? "" : " < ";
    for (size_t i = 0; i < layer.size(); ++i) {
      line += (i == 0 ? "`" : ", `") + layer[i] + "`";
    }
  }
  return line;
}

// The folders under a rule: the layers' and the ones apart.
std::vector<std::string> RuledFolders() {
  std::vector<std::string> folders;
  for (const auto& layer : Layers()) {
    folders.insert(folders.end(), layer.begin(), layer.end());
  }
  for (const auto& [folder, uses] : Apart()) {
    folders.push_back(folder);
  }
  return folders;
}

int LayerOf(const std::string& folder) {
  for (size_t i = 0; i < Layers().size(); ++i) {
    const auto& layer = Layers()[i];
    if (std::find(layer.begin(), layer.end(), folder) != layer.end()) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

// Why `from` may not use `to` ("" when it may). A folder the rules do not
// know (a system library's, in quotes) is not their business.
std::string Forbidden(const std::string& from, const std::string& to) {
  const bool apart_to = Apart().count(to) > 0;
  if (from == to || (LayerOf(to) < 0 && !apart_to && to != "tests" && to != "bench")) {
    return "";
  }
  if (const auto apart = Apart().find(from); apart != Apart().end()) {
    const std::vector<std::string>& uses = apart->second;
    if (std::find(uses.begin(), uses.end(), to) != uses.end()) {
      return "";
    }
    std::string list;
    for (const std::string& u : uses) {
      list += (list.empty() ? "" : ", ") + u + "/";
    }
    return from + "/ stands apart and uses only " + list;
  }
  if (LayerOf(from) < 0) {
    return "";  // tests/, bench/: everything
  }
  if (LayerOf(to) < 0) {
    return to + "/ is outside the layers, and no layer uses it";
  }
  if (LayerOf(to) == LayerOf(from)) {
    return to + "/ is in the same layer as " + from + "/";
  }
  return LayerOf(to) < LayerOf(from) ? "" : to + "/ is in a layer above " + from + "/";
}

// Every quoted include of a folder's code that the layers forbid, as
// "FILE:LINE: includes PATH: WHY" (FILE from root).
std::vector<std::string> IncludeViolations(const fs::path& root) {
  static const std::regex include(R"re(^\s*#\s*include\s*"([^"/]+)/([^"]*)")re");
  std::vector<std::string> found;
  for (const std::string& folder : RuledFolders()) {
    if (!fs::is_directory(root / folder)) {
      continue;
    }
    for (const auto& e : fs::recursive_directory_iterator(root / folder)) {
      const std::string ext = e.path().extension().string();
      if (!e.is_regular_file() || (ext != ".cc" && ext != ".h" && ext != ".cpp")) {
        continue;
      }
      std::ifstream in(e.path());
      int n = 0;
      for (std::string line; std::getline(in, line);) {
        ++n;
        std::smatch m;
        if (!std::regex_search(line, m, include)) {
          continue;
        }
        if (const std::string why = Forbidden(folder, m[1]); !why.empty()) {
          found.push_back(fs::relative(e.path(), root).string() + ":" + std::to_string(n) +
                          ": includes " + m[1].str() + "/" + m[2].str() + ": " + why);
        }
      }
    }
  }
  return found;
}

// The CMakeLists.txt files of the ruled folders, and of tests/ and bench/.
std::vector<std::pair<std::string, fs::path>> CMakeFiles(const fs::path& root) {
  std::vector<std::string> folders = RuledFolders();
  folders.insert(folders.end(), {"tests", "bench"});
  std::vector<std::pair<std::string, fs::path>> files;
  for (const std::string& folder : folders) {
    if (!fs::is_directory(root / folder)) {
      continue;
    }
    for (const auto& e : fs::recursive_directory_iterator(root / folder)) {
      if (e.is_regular_file() && e.path().filename() == "CMakeLists.txt") {
        files.emplace_back(folder, e.path());
      }
    }
  }
  return files;
}

// Every link of a folder's CMakeLists.txt to a target of another folder that
// the layers forbid, as "FILE:LINE: TARGET links DEP: WHY".
std::vector<std::string> LinkViolations(const fs::path& root) {
  static const std::regex defined(R"re(add_(library|executable)\(\s*([\w-]+))re");
  const auto files = CMakeFiles(root);
  std::map<std::string, std::string> owner;  // target -> the folder that defines it
  for (const auto& [folder, path] : files) {
    const std::string text = ReadFile(path.string());
    for (std::sregex_iterator it(text.begin(), text.end(), defined), end; it != end; ++it) {
      owner[(*it)[2]] = folder;
    }
  }
  std::vector<std::string> found;
  static const std::regex token(R"re([\w:-]+)re");
  for (const auto& [folder, path] : files) {
    std::ifstream in(path);
    int n = 0;
    std::string target;  // inside target_link_libraries( when not empty
    for (std::string line; std::getline(in, line);) {
      ++n;
      line = line.substr(0, line.find('#'));
      if (const size_t at = line.find("target_link_libraries("); at != std::string::npos) {
        line = line.substr(at + std::string("target_link_libraries(").size());
        target = "?";
      } else if (target.empty()) {
        continue;
      }
      const bool closes = line.find(')') != std::string::npos;
      line = line.substr(0, line.find(')'));
      for (std::sregex_iterator it(line.begin(), line.end(), token), end; it != end; ++it) {
        const std::string t = (*it)[0];
        if (target == "?") {
          target = t;
          continue;
        }
        const auto o = owner.find(t);
        if (o == owner.end()) {
          continue;
        }
        if (const std::string why = Forbidden(folder, o->second); !why.empty()) {
          found.push_back(fs::relative(path, root).string() + ":" + std::to_string(n) + ": " +
                          target + " links " + t + ": " + why);
        }
      }
      if (closes) {
        target.clear();
      }
    }
  }
  return found;
}

std::string Lines(const std::vector<std::string>& v) {
  std::string all;
  for (const std::string& s : v) {
    all += s + "\n";
  }
  return all;
}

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
  const std::vector<std::string> dirs = RuledFolders();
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

TEST(SourceRulesTest, NoFolderUsesALayerAboveItOrBesideIt) {
  const fs::path root = SourcePath("");
  for (const std::string& folder : RuledFolders()) {
    ASSERT_TRUE(fs::is_directory(root / folder)) << folder << "/ is in the rules but not the tree";
  }
  const std::vector<std::string> includes = IncludeViolations(root);
  EXPECT_TRUE(includes.empty()) << "includes the layers forbid (tests/unit/source_rules_test.cc, "
                                   "Layers()):\n"
                                << Lines(includes);
  const std::vector<std::string> links = LinkViolations(root);
  EXPECT_TRUE(links.empty()) << "links the layers forbid:\n" << Lines(links);
}

TEST(SourceRulesTest, TheLayerCheckNamesTheFileAndLineOfEveryIncludeItForbids) {
  TempDir tree;
  tree.Write(
      "core/status.h",
      "// status\n#include \"core/names.h\"\n#include \"worker/loop.h\"\n#include <vector>\n");
  tree.Write("orchestrator/daemon.cc",
             "#include \"reports/batch_reports.h\"\n"
             "  #  include \"worker/process.h\"\n");
  tree.Write("sim/world.cc", "#include \"trainer/predict.h\"\n#include \"db/store.h\"\n");
  tree.Write("db/store.cc", "#include \"tests/support/temp_dir.h\"\n");
  tree.Write("reports/sprt_report.cc",
             "// #include \"cli/main.h\" in a comment\n"
             "#include \"client/routes.h\"\n#include \"gtest/gtest.h\"\n");
  tree.Write("cli/main.cc", "#include \"orchestrator/daemon.h\"\n#include \"worker/loop.h\"\n");
  tree.Write("tests/unit/a_test.cc", "#include \"cli/main.h\"\n#include \"sim/world.h\"\n");
  tree.Write("bench/a_bench.cc", "#include \"cli/main.h\"\n");
  EXPECT_THAT(
      IncludeViolations(tree.path()),
      ::testing::UnorderedElementsAre(
          "core/status.h:3: includes worker/loop.h: worker/ is in a layer above core/",
          "orchestrator/daemon.cc:2: includes worker/process.h: worker/ is in the same layer as "
          "orchestrator/",
          "sim/world.cc:2: includes db/store.h: sim/ stands apart and uses only core/, "
          "analysis/, trainer/",
          "db/store.cc:1: includes tests/support/temp_dir.h: tests/ is outside the layers, and "
          "no layer uses it"));
}

TEST(SourceRulesTest, TheLayerCheckNamesTheLineOfEveryLinkItForbids) {
  TempDir tree;
  tree.Write("worker/CMakeLists.txt", "add_library(kickoff_worker STATIC a.cc)\n");
  tree.Write("cli/CMakeLists.txt",
             "add_library(kickoff_cli STATIC a.cc)\n"
             "target_link_libraries(kickoff_cli PUBLIC kickoff_worker kickoff_orchestrator)\n");
  tree.Write("orchestrator/CMakeLists.txt",
             "add_library(kickoff_orchestrator STATIC a.cc)\n"
             "add_executable(kickoffd main.cc)\n"
             "# target_link_libraries(kickoffd kickoff_worker) in a comment\n"
             "target_link_libraries(kickoffd PRIVATE kickoff_orchestrator\n"
             "  kickoff_cli CLI11::CLI11)\n");
  tree.Write("tests/CMakeLists.txt",
             "add_executable(all_tests a.cc)\n"
             "target_link_libraries(all_tests kickoff_cli kickoff_worker)\n");
  EXPECT_THAT(LinkViolations(tree.path()),
              ::testing::ElementsAre("orchestrator/CMakeLists.txt:5: kickoffd links kickoff_cli: "
                                     "cli/ is in a layer above orchestrator/"));
}

// docs/ARCHITECTURE.md shows the layers as Layers() has them, with a row
// for each folder under the rules in its table, and every path it names in
// backquotes is a file or folder of the tree (a name without a folder,
// `x_test.cc`, a file of that name somewhere in it).
TEST(SourceRulesTest, TheArchitecturePageShowsTheLayersAndNamesOnlyWhatExists) {
  const fs::path root = SourcePath("");
  const std::string page = ReadFile(SourcePath("docs/ARCHITECTURE.md"));
  ASSERT_FALSE(page.empty());
  EXPECT_NE(page.find(LayerLine()), std::string::npos) << "the page does not show " << LayerLine();
  for (const std::string& folder : RuledFolders()) {
    EXPECT_NE(page.find("| `" + folder + "/` |"), std::string::npos)
        << "the page's table of the layers has no row for " << folder << "/";
  }
  std::set<std::string> names;  // the file names of the tree
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it) {
    const std::string name = it->path().filename().string();
    if (it.depth() == 0 && (name == ".git" || name.rfind("build", 0) == 0)) {
      it.disable_recursion_pending();  // not the sources
      continue;
    }
    names.insert(name);
  }
  static const std::regex quoted(R"re(`([^`\s]+)`)re");
  static const std::regex file(R"re(^[\w.-]+\.(h|cc|js|sh|md|txt|json)$)re");
  static const std::regex path(R"re(^[\w.-]+(/[\w.-]+)*/?$)re");
  int paths = 0;
  std::vector<std::string> missing;
  for (std::sregex_iterator it(page.begin(), page.end(), quoted), end; it != end; ++it) {
    const std::string t = (*it)[1];
    if (t.find('/') != std::string::npos && std::regex_match(t, path)) {
      ++paths;
      if (!fs::exists(root / t) || (t.back() == '/' && !fs::is_directory(root / t))) {
        missing.push_back(t);
      }
    } else if (std::regex_match(t, file)) {
      ++paths;
      if (names.count(t) == 0) {
        missing.push_back(t);
      }
    }
  }
  EXPECT_GT(paths, 50);  // the page was read
  EXPECT_TRUE(missing.empty()) << "docs/ARCHITECTURE.md names what the tree does not have:\n"
                               << Lines(missing);
}

}  // namespace
}  // namespace kickoff::testing
