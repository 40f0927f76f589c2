#include "tests/browser/dashboard_fixture.h"

#include <signal.h>

#include "analysis/rcg_reader.h"
#include "tests/support/stored_match.h"
#include "tests/support/subprocess.h"

namespace kickoff::testing {

using nlohmann::json;
using namespace std::chrono_literals;

CppLog ReadWithCpp(const std::string& path, size_t step) {
  struct Sampler : analysis::RcgHandler {
    size_t step = 1, shows = 0;
    std::string mode = "before_kick_off";
    int ls = 0, rs = 0;
    CppLog out;
    void OnPlayMode(int, std::string_view m) override { mode = std::string(m); }
    void OnTeam(const analysis::RcgTeam& t) override {
      ls = t.left_score;
      rs = t.right_score;
    }
    void OnDamage(int64_t, std::string_view) override { ++out.damaged; }
    void OnShow(const analysis::RcgShow& show) override {
      if (shows++ % step != 0) {
        return;
      }
      int on[2] = {0, 0};
      for (size_t i = 0; i < show.players.size(); ++i) {
        on[i < 11 ? 0 : 1] += show.players[i].present() ? 1 : 0;
      }
      out.samples.push_back(
          json::array({show.time, mode, ls, rs, show.ball_x, show.ball_y, on[0], on[1]}));
    }
  } sampler;
  sampler.step = step;
  EXPECT_TRUE(analysis::ReadRcg(path, sampler).ok());
  return sampler.out;
}

std::string ReadWithJs(const std::string& target, size_t step) {
  return "import('/ui/assets/rcg.js').then(m => m.readRcg('" + target +
         "')).then(log => ({damaged: log.damaged, cutShort: log.cutShort, samples: "
         "log.frames.filter((f, i) => i % " +
         std::to_string(step) +
         " === 0).map(f => [f.time, f.mode, f.ls, f.rs, f.ball[0], f.ball[1], "
         "[...f.states.slice(0, 11)].filter(s => s & 1).length, [...f.states.slice(11)].filter(s "
         "=> s & 1).length])}))";
}

std::string Problems(const Browser& b) {
  std::string s;
  for (const std::string& p : b.problems()) {
    s += "\n  " + p;
  }
  return s;
}

std::string PlotDrawn(const std::string& key) {
  return "(() => { const c = document.querySelector('[data-plot=\"" + key +
         "\"] canvas'); if (!c) return false; const d = c.getContext('2d').getImageData(0, 0, "
         "c.width, c.height).data; return d.some((v, i) => i % 4 === 3 && v > 0); })()";
}

void DashboardTest::StartCluster(const std::vector<std::string>& daemon_args,
                                 const std::vector<std::string>& worker_args,
                                 const std::string& host) {
  cluster_ = std::make_unique<Cluster>(30, std::vector<std::string>{}, host, daemon_args);
  batch_ = cluster_->Submit(2, 3);
  Subprocess& worker = cluster_->StartWorker("w", 2, "", worker_args);
  ASSERT_TRUE(cluster_->WaitFinished(batch_, 120s)) << cluster_->Show(batch_).dump();
  // No worker from here on: batches submitted by the tests stay queued.
  worker.Signal(SIGTERM);
  ASSERT_TRUE(worker.Wait(30s).has_value());
}

void DashboardTest::StartBrowser() {
  Result<std::unique_ptr<Browser>> b = Browser::Launch(dir_.path());
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  browser_ = std::move(b).value();
}

std::string DashboardTest::LoginUrl() {
  const std::string out = Kickoff({"ui"});
  return out.substr(0, out.find('\n'));
}

void DashboardTest::LogIn() {
  ASSERT_TRUE(browser_->Navigate(LoginUrl()).ok());
  ASSERT_TRUE(browser_->WaitFor("location.pathname === '/ui/'").ok());
}

void DashboardTest::Open(const std::string& path) {
  ASSERT_TRUE(browser_->Navigate(cluster_->url() + path).ok()) << path;
}

Result<int64_t> DashboardTest::StoreLoggedMatch(const std::string& log) {
  const int64_t batch = cluster_->SubmitSpec(OneMatchSpec());
  client::HttpCoordinator api(cluster_->endpoint());
  return StoreLog(api, batch, log);
}

std::string DashboardTest::Kickoff(const std::vector<std::string>& args, int code) {
  std::vector<std::string> argv = {BinaryPath("kickoff")};
  argv.insert(argv.end(), args.begin(), args.end());
  CommandOutput r = RunCommand(
      argv, {{"KICKOFF_URL", cluster_->url()}, {"KICKOFF_TOKEN_FILE", cluster_->token_file()}});
  EXPECT_EQ(r.code, code) << json(args).dump() << ": " << r.err;
  return r.out;
}

std::string DashboardTest::Shot(const std::string& name) {
  const std::string path = ScreenshotDir() + "/" + name + ".png";
  EXPECT_TRUE(browser_->Screenshot(path).ok());
  return path;
}

json DashboardTest::Eval(const std::string& js) {
  Result<json> v = browser_->Evaluate(js);
  EXPECT_TRUE(v.ok()) << v.status().ToString();
  return v.ok() ? *v : json();
}

}  // namespace kickoff::testing
