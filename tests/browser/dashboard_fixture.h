// The fixture of the dashboard's browser tests: a kickoffd process with one
// finished minisim batch and no worker left (batches the tests submit stay
// queued), headless Chromium (tests/support/browser.h), and what the tests
// compare the pages with (the C++ reader's samples of a log, `kickoff`'s own
// output). Tests only.
#ifndef KICKOFF_TESTS_BROWSER_DASHBOARD_FIXTURE_H_
#define KICKOFF_TESTS_BROWSER_DASHBOARD_FIXTURE_H_

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "client/coordinator_api.h"
#include "core/status.h"
#include "tests/support/browser.h"
#include "tests/support/cluster.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {

// What the C++ reader finds at every `step`-th show of a log: time, play
// mode, score, ball, players on the pitch per side; and, last, the count of
// damaged lines it skipped.
struct CppLog {
  nlohmann::json samples = nlohmann::json::array();
  int damaged = 0;
};
CppLog ReadWithCpp(const std::string& path, size_t step);

// The same, in the page, by ui/rcg.js from the artifact at `target`:
// {samples, damaged, cutShort} as a JavaScript expression to evaluate.
std::string ReadWithJs(const std::string& target, size_t step);

// The page's problems, one a line, for a failure's message.
std::string Problems(const Browser& b);

// Whether the canvas of the plot `key` ([data-plot=key]) has drawn pixels,
// as a JavaScript expression.
std::string PlotDrawn(const std::string& key);

class DashboardTest : public ::testing::Test {
 protected:
  void SetUp() override { Start(); }

  // kickoffd with `daemon_args` on `host`; the batch of 2 pairings and 3
  // rounds played by a worker with `worker_args`, which is then stopped; the
  // browser. Each runs in the network namespace of the thread that calls it.
  void StartCluster(const std::vector<std::string>& daemon_args = {},
                    const std::vector<std::string>& worker_args = {},
                    const std::string& host = "127.0.0.1");
  void StartBrowser();
  void Start() {
    StartCluster();
    StartBrowser();
  }

  // A fresh one-time login address from `kickoff ui`.
  std::string LoginUrl();
  void LogIn();
  // Opens a page of the dashboard (a path such as /ui/batches/3).
  void Open(const std::string& path);

  // A match of a new batch whose log is `log` (gzip).
  Result<int64_t> StoreLoggedMatch(const std::string& log);

  // `kickoff ARGS...` against the cluster: its stdout, expecting exit `code`.
  std::string Kickoff(const std::vector<std::string>& args, int code = 0);

  std::string Shot(const std::string& name);

 public:
  nlohmann::json Eval(const std::string& js);
  // ui/rcg.js's reading of the artifact at target (ReadWithJs).
  nlohmann::json Read(const std::string& target, size_t step) {
    return Eval(ReadWithJs(target, step));
  }

 protected:
  TempDir dir_;
  std::unique_ptr<Cluster> cluster_;
  int64_t batch_ = 0;
  std::unique_ptr<Browser> browser_;
};

}  // namespace kickoff::testing

#endif  // KICKOFF_TESTS_BROWSER_DASHBOARD_FIXTURE_H_
