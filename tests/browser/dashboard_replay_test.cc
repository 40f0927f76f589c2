// The replay of a match on its page, and ui/rcg.js against the C++ reader
// (analysis/rcg_reader.h) on real and damaged logs. Label `browser`.
#include <chrono>
#include <filesystem>

#include "tests/browser/dashboard_fixture.h"
#include "tests/support/subprocess.h"
#include "worker/run_files.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

TEST_F(DashboardTest, TheReplayOfARealMatchShowsTheLogsScoreAtACycleAndMovesWhenPlayed) {
  const std::string log = SharedData("20261214023140-LEFT_1-vs-RIGHT_4.rcg.gz");
  if (!std::filesystem::exists(log)) {
    GTEST_SKIP() << "no real logs at " << log;
  }
  Result<int64_t> stored = StoreLoggedMatch(log);
  ASSERT_TRUE(stored.ok()) << stored.status().ToString();
  LogIn();
  // The moment to open at, and what the C++ reader says the log has there.
  const json samples = ReadWithCpp(log, 1).samples;
  const json* at = nullptr;
  for (const json& f : samples) {
    if (f[0] >= 3844) {
      at = &f;
      break;
    }
  }
  ASSERT_NE(at, nullptr);
  Open("/ui/matches/" + std::to_string(*stored) + "#t=3844");
  ASSERT_TRUE(browser_
                  ->WaitFor("document.querySelector('#replay-cycle')?.textContent === 'cycle " +
                            std::to_string((*at)[0].get<int>()) + "'")
                  .ok())
      << Eval("document.querySelector('#replay-cycle')?.textContent").dump() << Problems(*browser_);
  EXPECT_EQ(Eval("document.querySelector('#replay-score').textContent"),
            "LEFT " + std::to_string((*at)[2].get<int>()) + " : " +
                std::to_string((*at)[3].get<int>()) + " RIGHT");
  EXPECT_EQ(Eval("document.querySelector('#replay-mode').textContent"), (*at)[1]);
  Shot("replay-real");

  // Played, it moves: the cycle goes on and the picture changes.
  const std::string pixels =
      "(() => { const c = document.querySelector('#replay-canvas'); const d = "
      "c.getContext('2d').getImageData(0, 0, c.width, c.height).data; let h = 0; for (let i = 0; i "
      "< d.length; i += 97) h = (h * 31 + d[i]) | 0; return h; })()";
  const json before = Eval(pixels);
  ASSERT_TRUE(browser_->PressKey(" ").ok());
  ASSERT_TRUE(browser_
                  ->WaitFor("window.kickoffReplay.log.frames[Math.floor(window.kickoffReplay"
                            ".pos)].time >= " +
                            std::to_string((*at)[0].get<int>() + 10))
                  .ok());
  EXPECT_NE(Eval(pixels), before);
  ASSERT_TRUE(browser_->PressKey(" ").ok());  // pause
  // The address keeps the moment.
  EXPECT_THAT(Eval("location.hash").get<std::string>(), ::testing::StartsWith("#t="));
  // A step with the arrow key moves one show on.
  const json pos = Eval("Math.floor(window.kickoffReplay.pos)");
  ASSERT_TRUE(browser_->PressKey("ArrowRight").ok());
  EXPECT_EQ(Eval("Math.floor(window.kickoffReplay.pos)"), pos.get<int>() + 1);
  // Space on the focused Play button toggles once, not twice (the key and
  // the button's own activation).
  Eval("document.querySelector('#replay-play').focus()");
  ASSERT_TRUE(browser_->PressKey(" ").ok());
  EXPECT_EQ(Eval("window.kickoffReplay.playing"), true);
  EXPECT_EQ(Eval("document.querySelector('#replay-play').textContent"), "Pause");
  ASSERT_TRUE(browser_->PressKey(" ").ok());
  EXPECT_EQ(Eval("window.kickoffReplay.playing"), false);
  EXPECT_TRUE(browser_->problems().empty()) << Problems(*browser_);
}

// Reads the gzip log `log` with both readers (ui/rcg.js through a match
// stored with it): the same time, play mode, score, ball and players on the
// pitch at every `step`-th show, and the same count of damaged lines.
void ExpectBothReadersAgree(DashboardTest& t, Result<int64_t> stored, const std::string& log,
                            size_t step) {
  ASSERT_TRUE(stored.ok()) << stored.status().ToString();
  const json js = t.Read("/v1/tasks/" + std::to_string(*stored) + "/artifacts/game.rcg.gz", step);
  const CppLog cpp = ReadWithCpp(log, step);
  ASSERT_EQ(js["samples"].size(), cpp.samples.size()) << log;
  for (size_t i = 0; i < cpp.samples.size(); ++i) {
    ASSERT_EQ(js["samples"][i], cpp.samples[i]) << log << " sample " << i;
  }
  EXPECT_EQ(js["damaged"], cpp.damaged) << log;
  EXPECT_EQ(js["cutShort"], false) << log;
}

// On ../shared/data's real logs (rcssserver 19, v6; rcssserver 15, v5), at
// every 25th show.
TEST_F(DashboardTest, TheJavaScriptReaderAgreesWithTheCppReaderOnTheRealLogs) {
  LogIn();
  int read = 0;
  for (const std::string name : {"20261214023140-LEFT_1-vs-RIGHT_4.rcg.gz",
                                 "20190314135110-CYRUS_0-vs-HELIOS2018_1.rcg.gz"}) {
    const std::string log = SharedData(name);
    if (!std::filesystem::exists(log)) {
      continue;
    }
    ExpectBothReadersAgree(*this, StoreLoggedMatch(log), log, 25);
    ++read;
  }
  if (read == 0) {
    GTEST_SKIP() << "no real logs in ../shared/data";
  }
  EXPECT_TRUE(browser_->problems().empty()) << Problems(*browser_);
}

// On the small logs of tests/fixtures/rcg, at every show: v4 with damaged
// lines (a player's coordinate that is not a number, a record cut in the
// middle), v5, v6 with penalties; and a log whose last line was cut when
// the server died, gzipped whole (as a worker keeps a crashed match's log).
TEST_F(DashboardTest, TheJavaScriptReaderAgreesWithTheCppReaderOnDamagedAndSmallLogs) {
  LogIn();
  std::vector<std::string> logs;
  for (const std::string name : {"v4_damaged.rcg", "v5_small.rcg", "v6_penalties.rcg"}) {
    logs.push_back(SourcePath("tests/fixtures/rcg/" + name));
  }
  const std::string text = ReadFile(logs[1]);
  logs.push_back(dir_.Write("cut.rcg", text.substr(0, text.rfind("(show ") + 200)));
  for (const std::string& log : logs) {
    const std::string gz = dir_.File(std::filesystem::path(log).filename().string() + ".gz");
    ASSERT_TRUE(worker::GzipTo(log, gz).ok());
    ExpectBothReadersAgree(*this, StoreLoggedMatch(gz), gz, 1);
  }
  EXPECT_TRUE(browser_->problems().empty()) << Problems(*browser_);
}

// A compressed stream cut in the middle (a broken file): the reader keeps
// every show before the cut, as the C++ reader does, says it is cut short,
// and the page says so instead of failing.
TEST_F(DashboardTest, ALogWhoseCompressedStreamIsCutShortIsReplayedUpToTheCut) {
  const std::string real = SharedData("20190314135110-CYRUS_0-vs-HELIOS2018_1.rcg.gz");
  if (!std::filesystem::exists(real)) {
    GTEST_SKIP() << "no real logs at " << real;
  }
  const std::string bytes = ReadFile(real);
  const std::string cut = dir_.Write("cut.rcg.gz", bytes.substr(0, bytes.size() / 2));
  Result<int64_t> stored = StoreLoggedMatch(cut);
  ASSERT_TRUE(stored.ok()) << stored.status().ToString();
  LogIn();
  const json js = Read("/v1/tasks/" + std::to_string(*stored) + "/artifacts/game.rcg.gz", 1);
  const CppLog cpp = ReadWithCpp(cut, 1);
  EXPECT_EQ(js["cutShort"], true);
  EXPECT_EQ(js["damaged"], cpp.damaged);  // the cut, and the line it cut
  ASSERT_GT(cpp.samples.size(), 100u);
  // Every show before the cut, the C++ reader's.
  ASSERT_EQ(js["samples"].size(), cpp.samples.size());
  for (size_t i = 0; i < js["samples"].size(); ++i) {
    ASSERT_EQ(js["samples"][i], cpp.samples[i]) << "show " << i;
  }
  Open("/ui/matches/" + std::to_string(*stored));
  ASSERT_TRUE(browser_->WaitFor("window.kickoffReplay?.log?.done").ok()) << Problems(*browser_);
  EXPECT_THAT(Eval("document.querySelector('#replay-status').textContent").get<std::string>(),
              HasSubstr("cut short"));
  EXPECT_TRUE(browser_->problems().empty()) << Problems(*browser_);
}

// With a shared artifact root (kickoffd and the worker with --artifact-root)
// the logs never went through kickoffd: the match page lists them where they
// are, its downloads are their bytes, and the replay reads the log in place.
class SharedRootDashboardTest : public DashboardTest {
 protected:
  void SetUp() override {
    const std::string root = root_.File("root");
    StartCluster({"--artifact-root", root}, {"--artifact-root", root});
    StartBrowser();
  }
  TempDir root_;
};

TEST_F(SharedRootDashboardTest, AMatchWhoseLogsAreInTheSharedRootIsShownAndReplayed) {
  LogIn();
  const json row = cluster_->Results(batch_)["matches"][0];
  const std::string task = std::to_string(row["task"].get<int64_t>());
  const json info = cluster_->Get("/v1/tasks/" + task + "/artifacts/game.rcg.gz?info=1");
  ASSERT_EQ(info["location"], "shared") << info.dump();
  Open("/ui/matches/" + task);
  ASSERT_TRUE(browser_->WaitFor("document.querySelector('#artifacts tbody tr')").ok())
      << Problems(*browser_);
  for (const json& a : row["artifacts"]) {
    const std::string name = a["name"].get<std::string>();
    EXPECT_EQ(
        Eval("(async () => { const a = [...document.querySelectorAll('#artifacts a')]"
             ".find(x => x.textContent === '" +
             name +
             "'); const r = await fetch(a.href); return (await r.arrayBuffer()).byteLength; })()"),
        a["size"])
        << name;
  }
  ASSERT_TRUE(browser_->WaitFor("window.kickoffReplay?.log?.done").ok()) << Problems(*browser_);
  const std::string path = root_.File("root") + "/" + info["path"].get<std::string>();
  const CppLog cpp = ReadWithCpp(path, 1);
  EXPECT_EQ(Eval("window.kickoffReplay.log.frames.length"), cpp.samples.size());
  EXPECT_EQ(Eval("window.kickoffReplay.log.damaged"), 0);
  Shot("match-shared-root");
  EXPECT_TRUE(browser_->problems().empty()) << Problems(*browser_);
}

}  // namespace
}  // namespace kickoff::testing
