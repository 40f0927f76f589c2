// Strings from outside (issue 37, item 7) through the real commands: a batch
// on kickoffd (in this process, on loopback) whose worker name, completion
// error and detail hold terminal escapes and formulas, and whose team name,
// label and name (written into its database, as a data directory from
// elsewhere would have them) do too, read back with `--data` as the CLI
// reads any data directory. results (text, md, csv, json), batches, status,
// watch (which `kickoff run` ends with) and the reports print none of their
// control characters, and csv neutralises the formulas. And `kickoff run`
// itself, of a server whose stderr holds escapes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>

#include <memory>
#include <set>
#include <sstream>

#include "cli/api_commands.h"
#include "cli/local_data.h"
#include "cli/run_command.h"
#include "core/exit_code.h"
#include "orchestrator/daemon.h"
#include "reports/report_command.h"
#include "tests/support/daemon.h"
#include "tests/support/temp_dir.h"

namespace kickoff::cli {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;

// Sets the window title, clears the screen, overwrites the line.
const std::string kWorker = "=HYPERLINK(\"http://x\")\x1b]0;owned\a\x1b[2J\r\nnode7";
// A formula, a colour, a carriage return and CSI as one C1 character.
const std::string kError =
    "+cmd|' /C calc'!A0\x1b[31m\rfine\xC2\x9B"
    "2J";
// A hidden link and a right-to-left override.
const std::string kDetail =
    "-2+3\x1b]8;;http://evil\a link\x1b]8;;\a\xE2\x80\xAE"
    "txt.exe\r\nmore";
const std::string kTeam = "@SUM(1)\x1b[2Jteam";
const std::string kLabel = "lbl\x1b]0;title\a\x7f";
const std::string kName = "demo\x1b[2J\r";

// The first control a terminal would act on in s, other than a line feed
// (C0, DEL, C1 in UTF-8, a bidirectional override or isolate), as an
// offset; npos when there is none.
size_t FirstControl(const std::string& s) {
  for (size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    const auto next = [&](size_t k) {
      return i + k < s.size() ? static_cast<unsigned char>(s[i + k]) : 0;
    };
    if ((c < 0x20 && c != '\n') || c == 0x7F || (c == 0xC2 && next(1) >= 0x80 && next(1) <= 0x9F) ||
        (c == 0xE2 && next(1) == 0x80 && next(2) >= 0xAA && next(2) <= 0xAE) ||
        (c == 0xE2 && next(1) == 0x81 && next(2) >= 0xA6 && next(2) <= 0xA9)) {
      return i;
    }
  }
  return std::string::npos;
}

// What a command printed, with its exit code.
struct Printed {
  int code = -1;
  std::string out, err;
};

template <typename F>
Printed Capture(F command) {
  std::ostringstream out, err;
  Printed p;
  p.code = command(out, err);
  p.out = out.str();
  p.err = err.str();
  return p;
}

#define EXPECT_PRINTABLE(printed, what)                                                     \
  do {                                                                                      \
    const Printed& p_ = (printed);                                                          \
    EXPECT_EQ(FirstControl(p_.out), std::string::npos) << (what) << " stdout:\n" << p_.out; \
    EXPECT_EQ(FirstControl(p_.err), std::string::npos) << (what) << " stderr:\n" << p_.err; \
  } while (0)

// A data directory with one batch of the demo on minisim (12 matches): one
// completed by kWorker, one invalid with kDetail, one whose attempt failed
// with kError, then the batch cancelled; kickoffd stopped, then its left
// teams renamed kTeam, its label kLabel and its name kName in kickoff.db.
void MakeHostileBatch(const std::string& data) {
  {
    orchestrator::DaemonOptions options;
    options.data_dir = data;
    auto daemon = orchestrator::Daemon::Start(options);
    ASSERT_TRUE(daemon.ok()) << daemon.status().ToString();
    (*daemon)->RunInBackground();
    client::Endpoint ep;
    ep.port = (*daemon)->port();
    ep.token = (*daemon)->token();
    client::ApiClient api(ep);
    ASSERT_TRUE(api.Call("POST", "/v1/batches", kickoff::testing::DemoBody(1)).ok());
    auto lease = api.Call("POST", "/v1/lease",
                          json{{"worker", kWorker}, {"kinds", {"match"}}, {"slots", 3}});
    ASSERT_TRUE(lease.ok()) << lease.status().ToString();
    ASSERT_EQ((*lease)["tasks"].size(), 3u);
    const json provenance = {{"worker", kWorker}};
    const json completions[] = {
        {{"success", true},
         {"result",
          {{"outcome", "completed"},
           {"left_score", 2},
           {"right_score", 1},
           {"provenance", provenance}}}},
        {{"success", true},
         {"result",
          {{"outcome", "invalid"}, {"provenance", {{"worker", kWorker}, {"detail", kDetail}}}}}},
        {{"success", false}, {"error", kError}}};
    for (size_t i = 0; i < 3; ++i) {
      const json& t = (*lease)["tasks"][i];
      json body = completions[i];
      body["attempt_id"] = t["attempt_id"];
      auto done = api.Call(
          "POST", "/v1/tasks/" + std::to_string(t["id"].get<int64_t>()) + "/complete", body);
      ASSERT_TRUE(done.ok()) << done.status().ToString();
    }
    ASSERT_TRUE(api.Call("POST", "/v1/batches/1/cancel", json::object()).ok());
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((data + "/kickoff.db").c_str(), &db), SQLITE_OK);
  for (const auto& [sql, value] :
       {std::pair{"UPDATE tasks SET payload = json_set(payload, '$.match.left', ?) "
                  "WHERE kind = 'match' AND json_extract(payload, '$.match.left') = 'Cyrus2018'",
                  kTeam},
        std::pair{"UPDATE batches SET label = ?", kLabel},
        std::pair{"UPDATE batches SET name = ?", kName}}) {
    sqlite3_stmt* st = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(db, sql, -1, &st, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
    sqlite3_bind_text(st, 1, value.data(), static_cast<int>(value.size()), SQLITE_TRANSIENT);
    EXPECT_EQ(sqlite3_step(st), SQLITE_DONE) << sqlite3_errmsg(db);
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
}

class HostileStringsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    MakeHostileBatch(data_);
    if (HasFatalFailure()) {
      return;
    }
    auto local = LocalData::Open(data_);
    ASSERT_TRUE(local.ok()) << local.status().ToString();
    local_ = std::move(*local);
    api_ = std::make_unique<client::HttpCoordinator>(local_->endpoint());
  }

  kickoff::testing::TempDir dir_;
  std::string data_ = dir_.File("data");
  std::unique_ptr<LocalData> local_;
  std::unique_ptr<client::HttpCoordinator> api_;
};

TEST_F(HostileStringsTest, ResultsInEveryFormatPrintNoControlCharacter) {
  for (const char* format : {"text", "md", "csv", "json"}) {
    const Printed p = Capture(
        [&](std::ostream& o, std::ostream& e) { return Results(*api_, "1", format, o, e, data_); });
    EXPECT_EQ(p.code, 0) << format << ": " << p.err;
    EXPECT_PRINTABLE(p, format);
    // Shown, not dropped: each string is there with its escapes visible
    // (Markdown escapes their backslashes once more).
    if (std::string(format) != "json") {
      const bool md = std::string(format) == "md";
      for (std::string shown : {"\\x1b]0;owned\\x07\\x1b[2J\\r\\nnode7", "\\x1b[2Jteam",
                                "-2+3\\x1b]8;;http://evil\\x07 link", "\\u202etxt.exe\\r",
                                "\\x1b[31m\\rfine\\u009b2J"}) {
        for (size_t at = 0; md && (at = shown.find('\\', at)) != std::string::npos; at += 2) {
          shown.insert(at, 1, '\\');
        }
        EXPECT_THAT(p.out, HasSubstr(shown)) << format;
      }
    }
  }
}

TEST_F(HostileStringsTest, CsvCellsThatASpreadsheetWouldRunAreQuotedAsText) {
  const Printed p =
      Capture([&](std::ostream& o, std::ostream& e) { return Results(*api_, "1", "csv", o, e); });
  ASSERT_EQ(p.code, 0) << p.err;
  // worker, left team, reason (the detail; the error of a cancelled match).
  EXPECT_THAT(
      p.out, HasSubstr(",\"'=HYPERLINK(\"\"http://x\"\")\\x1b]0;owned\\x07\\x1b[2J\\r\\nnode7\","));
  EXPECT_THAT(p.out, HasSubstr("\n1,'@SUM(1)\\x1b[2Jteam,Helios2017,")) << p.out;
  EXPECT_THAT(p.out, HasSubstr(",'-2+3\\x1b]8;;http://evil\\x07 link"));
  EXPECT_THAT(p.out, HasSubstr(",'+cmd|' /C calc'!A0\\x1b[31m\\rfine\\u009b2J\n"));
  // Numbers stay numbers: the scores of the completed match.
  EXPECT_THAT(p.out, HasSubstr(",2,1,"));
  for (const std::string formula : {",=", ",+", ",-", ",@", ",\"=", ",\"+", ",\"-", ",\"@"}) {
    EXPECT_THAT(p.out, Not(HasSubstr(formula))) << p.out;
  }
}

TEST_F(HostileStringsTest, JsonKeepsTheStringsWholeAndEscaped) {
  const Printed p =
      Capture([&](std::ostream& o, std::ostream& e) { return Results(*api_, "1", "json", o, e); });
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_PRINTABLE(p, "json");
  const json rows = json::parse(p.out);
  ASSERT_TRUE(rows.is_array());
  std::set<std::string> workers, lefts, errors;
  for (const json& row : rows) {
    workers.insert(row.value("worker", ""));
    lefts.insert(row.value("left", ""));
    errors.insert(
        row.contains("error") && row["error"].is_string() ? row["error"].get<std::string>() : "");
  }
  EXPECT_TRUE(workers.count(kWorker));
  EXPECT_TRUE(lefts.count(kTeam));
  EXPECT_TRUE(errors.count(kError));
}

TEST_F(HostileStringsTest, BatchesStatusWatchAndTheReportsPrintNoControlCharacter) {
  for (const char* format : {"text", "md", "csv", "json"}) {
    const Printed p = Capture(
        [&](std::ostream& o, std::ostream& e) { return Batches(*api_, "", 20, format, o, e); });
    EXPECT_EQ(p.code, 0) << p.err;
    EXPECT_PRINTABLE(p, std::string("batches ") + format);
    if (std::string(format) == "md") {
      EXPECT_THAT(p.out, HasSubstr("lbl\\\\x1b]0;title\\\\x07\\\\x7f"));
    } else if (std::string(format) != "json") {
      EXPECT_THAT(p.out, HasSubstr("lbl\\x1b]0;title\\x07\\x7f")) << format;
    }
  }
  const Printed status =
      Capture([&](std::ostream& o, std::ostream& e) { return PrintStatus(*api_, "1", o, e); });
  EXPECT_EQ(status.code, 0) << status.err;
  EXPECT_PRINTABLE(status, "status");
  EXPECT_THAT(status.out, HasSubstr("demo\\x1b[2J\\r #1: "));
  // What `watch` and `kickoff run` end with: the progress, the outcomes and their reasons.
  const Printed watch =
      Capture([&](std::ostream& o, std::ostream& e) { return Watch(*api_, 1, o, e); });
  EXPECT_EQ(watch.code, kExitFailed) << watch.err;
  EXPECT_PRINTABLE(watch, "watch");
  EXPECT_THAT(watch.out, HasSubstr("invalid (1 match): -2+3\\x1b]8;;http://evil\\x07 link"));
  EXPECT_THAT(watch.out, HasSubstr("\\x1b[31m\\rfine\\u009b2J"));
  // And its reports: the summary per pairing, Table 3 in every format.
  auto results = api_->Results("1");
  ASSERT_TRUE(results.ok()) << results.status().ToString();
  EXPECT_EQ(FirstControl(reports::SummaryTable(*results)), std::string::npos)
      << reports::SummaryTable(*results);
  for (const char* format : {"text", "md", "csv", "json"}) {
    reports::Table3Flags flags;
    flags.batches = {"1"};
    flags.format = format;
    flags.baseline = "Cyrus2017";
    flags.candidate = kTeam;
    const Printed t3 = Capture([&](std::ostream& o, std::ostream& e) {
      return reports::ReportTable3(*api_, flags, o, e);
    });
    EXPECT_EQ(t3.code, 0) << t3.err;
    EXPECT_PRINTABLE(t3, std::string("table3 ") + format);
  }
}

TEST_F(HostileStringsTest, AnErrorQuotingTheCoordinatorPrintsNoControlCharacter) {
  // The coordinator's answer names what it was asked for, escapes included.
  for (const std::string batch : {"7\x1b]0;owned\a", "x\r\x1b[2K"}) {
    const Printed p =
        Capture([&](std::ostream& o, std::ostream& e) { return PrintStatus(*api_, batch, o, e); });
    EXPECT_NE(p.code, 0);
    EXPECT_FALSE(p.err.empty());
    EXPECT_PRINTABLE(p, "status of a batch id with escapes");
  }
}

// `kickoff run` of a server that writes escapes on its stderr and exits: the
// match's reason (that stderr's first line) in run's outcome summary.
TEST(HostileRunTest, RunsSummaryShowsWhatTheServerWroteAsEscapes) {
  kickoff::testing::TempDir dir;
  const std::string server =
      dir.Write("evil-server",
                "#!/bin/sh\nprintf '\\033]0;owned\\007\\033[2J\\r=cmd|calc \\302\\233 "
                "\\342\\200\\256txt\\n' >&2\nexit 3\n");
  ASSERT_EQ(::chmod(server.c_str(), 0755), 0);
  RunFlags flags;
  flags.submit.server = dir.Write(
      "evil.json",
      json{{"name", "evil"}, {"binary", server}, {"options", {{"server::synch_mode", true}}}}
          .dump());
  json teams = json::array();
  for (const char* name : {"A", "B"}) {  // never started: the server does not listen
    teams.push_back({{"name", name},
                     {"team_name", name},
                     {"argv", {"/bin/sleep", "30"}},
                     {"synch_mode", true}});
  }
  flags.submit.teams = dir.Write("teams.json", json{{"teams", teams}}.dump());
  flags.submit.spec = dir.Write(
      "spec.json", json{{"name", "hostile"},
                        {"seed", 1},
                        {"server", {{"profile", "evil"}}},
                        {"matchups", {{{"left", "A"}, {"right", "B"}, {"rounds", 1}}}},
                        {"limits", {{"attempts", 1}, {"match_seconds", 0}, {"stall_seconds", 60}}}}
                       .dump());
  flags.workers = 1;
  flags.data = dir.File("data");
  const Printed run =
      Capture([&](std::ostream& o, std::ostream& e) { return cli::Run(flags, o, e); });
  EXPECT_EQ(run.code, kExitFailed) << run.out << run.err;
  EXPECT_PRINTABLE(run, "run");
  EXPECT_THAT(run.out, HasSubstr("server_failed (1 match): the server exited before it listened "
                                 "(exit 3): \\x1b]0;owned\\x07\\x1b[2J\\r=cmd|calc \\u009b "
                                 "\\u202etxt\n"));
}

}  // namespace
}  // namespace kickoff::cli
