// Browser: headless Chromium (Debian's chromium) driven through the DevTools
// protocol over a pipe (--remote-debugging-pipe: commands in on descriptor
// 3, answers and events out on 4, each message JSON ended by a NUL), for the
// dashboard's tests and benchmarks. One page (a target attached in flat
// mode); calls are synchronous, events are read while waiting.
//
// What the page reports as wrong is collected in problems(): an uncaught
// exception, a console.error, a log entry of level error (a CSP violation, a
// resource that failed), a request that failed, or an answer of 400 and up.
//
// The browser runs in a process group of its own with a fresh profile
// directory; the destructor closes it and kills the group, so that none of
// its processes outlive the test. Tests only.
#ifndef KICKOFF_TESTS_SUPPORT_BROWSER_H_
#define KICKOFF_TESTS_SUPPORT_BROWSER_H_

#include <sys/types.h>

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/status.h"

namespace kickoff::testing {

class Browser {
 public:
  // Starts chromium with a profile under dir (its stderr in dir/chromium.log).
  // NotFound, saying how to install it, when there is no chromium.
  static Result<std::unique_ptr<Browser>> Launch(const std::string& dir, int width = 1280,
                                                 int height = 900);
  ~Browser();
  Browser(const Browser&) = delete;
  Browser& operator=(const Browser&) = delete;

  // Opens url in the page and waits for its load event.
  Status Navigate(const std::string& url,
                  std::chrono::milliseconds timeout = std::chrono::seconds(30));
  // The value of a JavaScript expression (promises awaited), as JSON; an
  // exception it throws is an error with its text.
  Result<nlohmann::json> Evaluate(const std::string& expression,
                                  std::chrono::milliseconds timeout = std::chrono::seconds(30));
  // Waits until the expression is truthy; DeadlineExceeded-like Unavailable
  // naming it (and its last value) when it is not within timeout.
  Status WaitFor(const std::string& expression,
                 std::chrono::milliseconds timeout = std::chrono::seconds(20));
  // A PNG of the whole page (up to 4,000 pixels down) as it is drawn now.
  Status Screenshot(const std::string& png_path);
  // Sends a key press (" ", "ArrowRight", "ArrowLeft", ...) to the page.
  Status PressKey(const std::string& key);
  // A raw DevTools call on the page's session; its result.
  Result<nlohmann::json> Call(const std::string& method, const nlohmann::json& params = {},
                              std::chrono::milliseconds timeout = std::chrono::seconds(30));

  const std::vector<std::string>& problems() const { return problems_; }
  void ClearProblems() { problems_.clear(); }
  pid_t pid() const { return pid_; }

 private:
  Browser() = default;
  Result<nlohmann::json> Send(const std::string& method, const nlohmann::json& params, bool on_page,
                              std::chrono::milliseconds timeout);
  // Reads messages until the answer to id arrives (or until `event`, when
  // id is 0); records the page's problems on the way.
  Result<nlohmann::json> ReadUntil(int64_t id, const std::string& event,
                                   std::chrono::steady_clock::time_point deadline);
  void Note(const nlohmann::json& event);

  pid_t pid_ = -1;
  int to_browser_ = -1, from_browser_ = -1;
  std::string inbox_;
  int64_t next_id_ = 1;
  std::string session_;
  std::vector<std::string> problems_;
  std::vector<nlohmann::json> events_;  // events seen while waiting, for ReadUntil(0, ...)
};

// Where a test's screenshots go: build/test-results/browser/ (made).
std::string ScreenshotDir();

}  // namespace kickoff::testing

#endif  // KICKOFF_TESTS_SUPPORT_BROWSER_H_
