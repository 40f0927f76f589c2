// The Cyrus2DBase variant that marks with the receiver model
// (integrations/cyrus2dbase, ctest label `real`): built into the prefix of
// KICKOFF_RCSS_PREFIX by integrations/cyrus2dbase/build.sh (at once when it
// is built already), then three short real matches (2 x 20 s) against
// helios-base through kickoffd and a worker: `cyrus2018-real`
// (configs/teams/rcss-kickoff.json) with a model and with a damaged one,
// and `cyrus2017-real` dumping its features. The team's stderr goes to a
// file of the test (its registry entry wrapped in `sh -c`), where each
// player's summary line is read. Skips, saying why, when the prefix is
// unset.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/dataset_writer.h"
#include "tests/support/cluster.h"
#include "tests/support/real_stack.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"
#include "trainer/mlp.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

json ReadJson(const std::string& path) { return json::parse(ReadFile(path)); }

json EntryNamed(const json& registry, const std::string& name) {
  for (const json& t : registry["teams"]) {
    if (t["name"] == name) {
      return t;
    }
  }
  ADD_FAILURE() << name << " is not in the registry";
  return json::object();
}

// A shipped entry under `name`, with `extra` arguments after its argv, its
// stderr appended to `err`.
json Wrapped(const json& shipped, const std::string& name, const std::vector<std::string>& extra,
             const std::string& err) {
  json t = shipped;
  t["name"] = name;
  json argv = json::array({"sh", "-c", "exec \"$0\" \"$@\" 2>>" + err});
  for (const json& a : shipped["argv"]) {
    argv.push_back(a);
  }
  for (const std::string& a : extra) {
    argv.push_back(a);
  }
  t["argv"] = argv;
  t.erase("model_argv");
  return t;
}

// The shipped entry of cyrus2018-real playing with `model` (its model_argv,
// {model} filled).
json Cyrus2018With(const json& shipped, const std::string& name, const std::string& model,
                   const std::string& err) {
  std::vector<std::string> extra;
  for (const json& a : shipped["model_argv"]) {
    extra.push_back(a == "{model}" ? model : a.get<std::string>());
  }
  return Wrapped(shipped, name, extra, err);
}

std::vector<std::string> LinesWith(const std::string& path, const std::string& what) {
  std::vector<std::string> out;
  std::istringstream in(ReadFile(path));
  for (std::string line; std::getline(in, line);) {
    if (line.find(what) != std::string::npos) {
      out.push_back(line);
    }
  }
  return out;
}

// With the model: 11 players, each with the model on, predictions made,
// none failed, marking by Eq. 2.
void ExpectModelOn(const std::string& err, const std::string& model) {
  const std::regex on("kickoff: receiver model on \\(" + model +
                      ", team HELIOS_BASE, level high\\): ([0-9]+) predictions, 0 failed, "
                      "[0-9.]+ us mean; player CYRUS2018 ([0-9]+) \\(l\\): marking Eq\\. 2, "
                      "[0-9]+ marking cycles, ([0-9]+) with the model \\(([0-9]+) changed the "
                      "marks\\), [0-9]+ marks");
  const std::vector<std::string> good_lines = LinesWith(err, "kickoff: receiver model");
  ASSERT_EQ(good_lines.size(), 11u) << ReadFile(err);
  std::set<int> players;
  int changed = 0;  // cycles whose marks the model changed, over the team
  for (const std::string& line : good_lines) {
    std::smatch m;
    ASSERT_TRUE(std::regex_search(line, m, on)) << line;
    EXPECT_GT(std::stoi(m[1]), 0) << line;
    EXPECT_EQ(m[1], m[3]) << line;  // every prediction was used for marking
    EXPECT_LE(std::stoi(m[4]), std::stoi(m[3])) << line;
    changed += std::stoi(m[4]);
    players.insert(std::stoi(m[2]));
    std::printf("[cyrus2018-real] %s\n", line.c_str());
  }
  EXPECT_EQ(players.size(), 11u);
  std::printf("[cyrus2018-real] the model changed the marks in %d cycles over the team\n", changed);
}

// With the damaged file: one line each saying why, then a summary saying
// it was off, marking by Eq. 1.
void ExpectModelOff(const std::string& err, const std::string& model) {
  EXPECT_EQ(LinesWith(err, "kickoff: receiver model off: " + model + ": ").size(), 11u)
      << ReadFile(err);
  const std::vector<std::string> bad_lines =
      LinesWith(err, "kickoff: receiver model off (" + model + ": ");
  ASSERT_EQ(bad_lines.size(), 11u) << ReadFile(err);
  for (const std::string& line : bad_lines) {
    EXPECT_THAT(line, ::testing::HasSubstr(" (r): marking Eq. 1, ")) << line;
    EXPECT_THAT(line, ::testing::HasSubstr(", 0 with the model (0 changed the marks), ")) << line;
  }
  std::printf("[cyrus2018-real, damaged model] %s\n", bad_lines[0].c_str());
}

// cyrus2017-real: no model, Eq. 1, not a word about a model until the
// summary; each player dumps its features with a shard's columns.
void ExpectEq1AndDumps(const std::string& err, const std::string& dump) {
  EXPECT_TRUE(LinesWith(err, "kickoff: receiver model off:").empty()) << ReadFile(err);
  const std::vector<std::string> plain_lines =
      LinesWith(err, "kickoff: receiver model off (no model given); player CYRUS2017 ");
  ASSERT_EQ(plain_lines.size(), 11u) << ReadFile(err);
  for (const std::string& line : plain_lines) {
    EXPECT_THAT(line, ::testing::HasSubstr(": marking Eq. 1, "));
    EXPECT_THAT(line, ::testing::HasSubstr("; features dump " + dump + ".l"));
  }
  const std::string header = analysis::ShardHeader(FeatureLevel::kHigh);
  const size_t columns = static_cast<size_t>(std::count(header.begin(), header.end(), ',')) + 1;
  int64_t rows = 0;
  for (int u = 1; u <= 11; ++u) {
    const std::string file = dump + ".l" + std::to_string(u) + ".csv";
    std::istringstream in(ReadFile(file));
    std::string line;
    ASSERT_TRUE(std::getline(in, line)) << file;
    EXPECT_EQ(line, header) << file;
    int64_t own = 0;
    while (std::getline(in, line)) {
      ++own;
      EXPECT_EQ(static_cast<size_t>(std::count(line.begin(), line.end(), ',')) + 1, columns);
      EXPECT_EQ(line.rfind("agent-l" + std::to_string(u) + ",", 0), 0u) << line.substr(0, 80);
      EXPECT_THAT(line, ::testing::MatchesRegex("agent-l[0-9]+,[0-9]+,[lr],(CYRUS2017,HELIOS_BASE|"
                                                "HELIOS_BASE,CYRUS2017),([1-9]|1[01]),.*,0,-1"))
          << line.substr(0, 80);
    }
    EXPECT_GT(own, 0) << file;
    rows += own;
  }
  std::printf("[cyrus2017-real] %s; %lld rows dumped in all\n", plain_lines[0].c_str(),
              static_cast<long long>(rows));
}

using Cyrus2dbaseKickoffTest = CyrusVariantTest;

TEST_F(Cyrus2dbaseKickoffTest, WithAModelItPredictsWithADamagedOneSaysWhyAndWithoutOneDumps) {
  Cluster c(30);
  const std::string good = c.dir().File("opponent.high.model");
  ASSERT_TRUE(trainer::Mlp({385, 256, 64, 11}, 5).Save(good, "high", "HELIOS_BASE").ok());
  const std::string text = ReadFile(good);
  const std::string bad = c.dir().Write("damaged.model", text.substr(0, text.size() / 2));
  const std::string good_err = c.dir().File("cyrus-good.stderr");
  const std::string bad_err = c.dir().File("cyrus-bad.stderr");
  const std::string plain_err = c.dir().File("cyrus-plain.stderr");
  const std::string dump = c.dir().File("features");

  const json shipped = ReadJson(SourcePath("configs/teams/rcss-kickoff.json"));
  const json cyrus = EntryNamed(shipped, "cyrus2018-real");
  ASSERT_EQ(cyrus["model_argv"], json::array({"--kickoff-model", "{model}"}));
  const json registry = {
      {"teams", json::array({Cyrus2018With(cyrus, "cyrus2018-good", good, good_err),
                             Cyrus2018With(cyrus, "cyrus2018-damaged", bad, bad_err),
                             Wrapped(EntryNamed(shipped, "cyrus2017-real"), "cyrus2017-dump",
                                     {"--kickoff-dump-features", dump}, plain_err),
                             EntryNamed(shipped, "HeliosBase")})}};
  const std::string teams = c.dir().Write("teams.json", registry.dump(2));
  const json batch = {
      {"name", "cyrus2018-real-short"},
      {"server", {{"profile", "rcssserver19"}, {"options", {{"server::half_time", 20}}}}},
      {"matchups",
       json::array({{{"left", "cyrus2018-good"}, {"right", "HeliosBase"}, {"rounds", 1}},
                    {{"left", "HeliosBase"}, {"right", "cyrus2018-damaged"}, {"rounds", 1}},
                    {{"left", "cyrus2017-dump"}, {"right", "HeliosBase"}, {"rounds", 1}}})},
      {"limits", {{"attempts", 1}, {"stall_seconds", 30}}}};
  const int64_t id = c.SubmitWith(batch, teams, SourcePath("configs/servers/rcssserver19.json"));
  c.StartWorker("real", 1);
  ASSERT_TRUE(c.WaitFinished(id, 330s)) << c.Show(id).dump();
  const json results = c.Results(id);
  std::string listed;
  for (const json& m : results["matches"]) {
    listed += m["left"].dump() + "-" + m["right"].dump() + " " + m.value("outcome", "") + "\n";
  }
  ASSERT_EQ(results["matches"].size(), 3u) << listed << c.Show(id).dump(1);
  for (const json& m : results["matches"]) {
    EXPECT_EQ(m.value("outcome", ""), "completed") << m.dump(2);
    EXPECT_EQ(m["validity"]["present_at_end"], json::array({11, 11})) << m.dump();
  }
  EXPECT_EQ(Cluster::MatchProcessesUnder(c.dir().File("work")), 0);

  ExpectModelOn(good_err, good);
  ExpectModelOff(bad_err, bad);
  ExpectEq1AndDumps(plain_err, dump);
}

}  // namespace
}  // namespace kickoff::testing
