#include "tests/support/browser.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "tests/support/subprocess.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string FindChromium() {
  for (const char* p : {"/usr/lib/chromium/chromium", "/usr/bin/chromium"}) {
    if (::access(p, X_OK) == 0) {
      return p;
    }
  }
  return "";
}

std::string Base64Decode(std::string_view in) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::string out;
  unsigned bits = 0;
  int have = 0;
  for (char c : in) {
    const int v = value(c);
    if (v < 0) {
      continue;  // '=' and line breaks
    }
    bits = (bits << 6) | static_cast<unsigned>(v);
    have += 6;
    if (have >= 8) {
      have -= 8;
      out += static_cast<char>((bits >> have) & 0xff);
    }
  }
  return out;
}

// In the child of fork: its own process group, gone with the test (even one
// killed by a signal), stdout and stderr to log, the DevTools pipe's ends
// as descriptors 3 (commands in) and 4 (answers out); then chromium.
[[noreturn]] void ExecBrowser(std::vector<std::string>& argv, const std::string& log, int commands,
                              int answers, pid_t parent) {
  ::setpgid(0, 0);
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) {
    ::_exit(127);
  }
  const int logfd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int devnull = ::open("/dev/null", O_RDONLY);
  ::dup2(devnull, 0);
  ::dup2(logfd, 1);
  ::dup2(logfd, 2);
  // Out of the way first: a pipe end may already be 3 or 4 (and dup2 onto
  // itself would leave its O_CLOEXEC set).
  const int r = ::fcntl(commands, F_DUPFD_CLOEXEC, 10);
  const int w = ::fcntl(answers, F_DUPFD_CLOEXEC, 10);
  ::dup2(r, 3);  // the copies do not close on exec
  ::dup2(w, 4);
  std::vector<char*> args;
  for (auto& a : argv) {
    args.push_back(a.data());
  }
  args.push_back(nullptr);
  ::execv(args[0], args.data());
  ::_exit(127);
}

}  // namespace

std::string ScreenshotDir() {
  const std::string dir = std::string(KICKOFF_BINARY_DIR) + "/test-results/browser";
  std::filesystem::create_directories(dir);
  return dir;
}

Result<std::unique_ptr<Browser>> Browser::Launch(const std::string& dir, int width, int height) {
  const std::string exe = FindChromium();
  if (exe.empty()) {
    return Status::NotFound(
        "no chromium in /usr/lib/chromium or /usr/bin: scripts/install-deps.sh installs Debian's "
        "chromium");
  }
  std::signal(SIGPIPE, SIG_IGN);  // a browser that died is an error of the write, not the end
  int in[2], out[2];  // in: we write, the browser reads (its fd 3); out: the reverse (fd 4)
  if (::pipe2(in, O_CLOEXEC) != 0 || ::pipe2(out, O_CLOEXEC) != 0) {
    return Status::IoError(std::string("pipe: ") + std::strerror(errno));
  }
  const std::string profile = dir + "/chromium-profile";
  std::filesystem::create_directories(profile);
  const std::string log = dir + "/chromium.log";
  std::vector<std::string> argv = {
      exe,
      "--headless",
      "--no-sandbox",  // the tests run as root
      "--disable-gpu",
      "--disable-dev-shm-usage",
      "--no-first-run",
      "--no-default-browser-check",
      "--disable-extensions",
      "--disable-background-networking",
      "--disable-component-update",
      "--disable-sync",
      "--disable-features=Translate,MediaRouter",
      "--hide-scrollbars",
      "--mute-audio",
      "--user-data-dir=" + profile,
      "--window-size=" + std::to_string(width) + "," + std::to_string(height),
      "--remote-debugging-pipe",
      "about:blank"};
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    return Status::IoError(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ExecBrowser(argv, log, in[0], out[1], parent);
  }
  ::setpgid(pid, pid);
  ::close(in[0]);
  ::close(out[1]);
  std::unique_ptr<Browser> b(new Browser);
  b->pid_ = pid;
  b->to_browser_ = in[1];
  b->from_browser_ = out[0];

  // One page, attached in flat mode: its messages carry its sessionId.
  KICKOFF_ASSIGN_OR_RETURN(json target, b->Send("Target.createTarget", {{"url", "about:blank"}},
                                                false, std::chrono::seconds(30)));
  KICKOFF_ASSIGN_OR_RETURN(
      json attached, b->Send("Target.attachToTarget",
                             {{"targetId", target.value("targetId", "")}, {"flatten", true}}, false,
                             std::chrono::seconds(30)));
  b->session_ = attached.value("sessionId", "");
  for (const char* domain : {"Page.enable", "Runtime.enable", "Log.enable", "Network.enable"}) {
    KICKOFF_RETURN_IF_ERROR(b->Call(domain).status());
  }
  return b;
}

Browser::~Browser() {
  if (pid_ > 0) {
    (void)Send("Browser.close", json::object(), false, std::chrono::seconds(5));
    for (int i = 0; i < 50; ++i) {
      int st = 0;
      if (::waitpid(pid_, &st, WNOHANG) == pid_) {
        pid_ = -pid_;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    const pid_t group = pid_ < 0 ? -pid_ : pid_;
    ::kill(-group, SIGKILL);  // renderers and helpers, whatever Browser.close left
    if (pid_ > 0) {
      int st = 0;
      ::waitpid(pid_, &st, 0);
    }
    // Its helpers, orphaned, may have come to this process when it is a
    // subreaper: reap those of the group too.
    for (int i = 0; i < 50; ++i) {
      int st = 0;
      while (::waitpid(-group, &st, WNOHANG) > 0) {
      }
      if (!ProcessGroupAlive(group)) {
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    int st = 0;
    while (::waitpid(-group, &st, WNOHANG) > 0) {
    }
  }
  if (to_browser_ >= 0) ::close(to_browser_);
  if (from_browser_ >= 0) ::close(from_browser_);
}

Result<json> Browser::Call(const std::string& method, const json& params,
                           std::chrono::milliseconds timeout) {
  return Send(method, params.is_null() ? json::object() : params, true, timeout);
}

Result<json> Browser::Send(const std::string& method, const json& params, bool on_page,
                           std::chrono::milliseconds timeout) {
  const int64_t id = next_id_++;
  json m = {{"id", id}, {"method", method}, {"params", params}};
  if (on_page) {
    m["sessionId"] = session_;
  }
  std::string bytes = m.dump();
  bytes.push_back('\0');
  size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::write(to_browser_, bytes.data() + sent, bytes.size() - sent);
    if (n < 0 && errno == EINTR) {
      continue;
    }
    if (n <= 0) {
      return Status::Unavailable("the browser went away (" + method + ")");
    }
    sent += static_cast<size_t>(n);
  }
  return ReadUntil(id, "", Clock::now() + timeout);
}

Result<json> Browser::ReadUntil(int64_t id, const std::string& event, Clock::time_point deadline) {
  if (id == 0) {
    for (auto it = events_.begin(); it != events_.end(); ++it) {
      if ((*it)["method"] == event) {
        json e = *it;
        events_.erase(events_.begin(), it + 1);
        return e;
      }
    }
    events_.clear();
  }
  while (true) {
    size_t end;
    while ((end = inbox_.find('\0')) != std::string::npos) {
      json m = json::parse(inbox_.substr(0, end), nullptr, false);
      inbox_.erase(0, end + 1);
      if (m.is_discarded()) {
        continue;
      }
      if (m.contains("id")) {
        if (m["id"] != id) {
          continue;  // the answer to a call given up on
        }
        if (m.contains("error")) {
          return Status::InvalidArgument("DevTools: " + m["error"].dump());
        }
        return m.value("result", json::object());
      }
      Note(m);
      if (id == 0 && m.value("method", "") == event) {
        return m;
      }
      if (id != 0) {
        events_.push_back(std::move(m));
        if (events_.size() > 10000) {
          events_.erase(events_.begin(), events_.begin() + 5000);
        }
      }
    }
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) {
      return Status::Unavailable("no answer from the browser in time" +
                                 (event.empty() ? "" : " (waiting for " + event + ")"));
    }
    pollfd p{from_browser_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(std::min<int64_t>(left.count(), 1000)));
    if (r < 0 && errno == EINTR) {
      continue;
    }
    if (r > 0) {
      char buf[65536];
      const ssize_t n = ::read(from_browser_, buf, sizeof buf);
      if (n <= 0) {
        return Status::Unavailable("the browser closed its pipe");
      }
      inbox_.append(buf, static_cast<size_t>(n));
    }
  }
}

void Browser::Note(const json& m) {
  const std::string method = m.value("method", "");
  const json& p = m.contains("params") ? m["params"] : json::object();
  if (method == "Runtime.exceptionThrown") {
    const json& d = p.value("exceptionDetails", json::object());
    std::string what = d.value("text", "");
    if (d.contains("exception")) {
      what += " " + d["exception"].value("description", "");
    }
    problems_.push_back("exception: " + what);
  } else if (method == "Runtime.consoleAPICalled") {
    const std::string type = p.value("type", "");
    if (type == "error" || type == "assert") {
      std::string text;
      for (const json& a : p.value("args", json::array())) {
        text += (a.contains("value") ? a["value"].dump() : a.value("description", "")) + " ";
      }
      problems_.push_back("console." + type + ": " + text);
    }
  } else if (method == "Log.entryAdded") {
    const json& e = p.value("entry", json::object());
    if (e.value("level", "") == "error") {
      problems_.push_back("log: " + e.value("text", "") + " " + e.value("url", ""));
    }
  } else if (method == "Network.loadingFailed") {
    if (!p.value("canceled", false)) {
      problems_.push_back("request failed: " + p.value("errorText", "") + " (" +
                          p.value("type", "") + ")");
    }
  } else if (method == "Network.responseReceived") {
    const json& r = p.value("response", json::object());
    if (r.value("status", 0) >= 400) {
      problems_.push_back("HTTP " + std::to_string(r.value("status", 0)) + ": " +
                          r.value("url", ""));
    }
  }
}

Status Browser::Navigate(const std::string& url, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  events_.clear();
  KICKOFF_ASSIGN_OR_RETURN(json nav, Call("Page.navigate", {{"url", url}}, timeout));
  if (nav.contains("errorText")) {
    return Status::Unavailable(url + ": " + nav["errorText"].get<std::string>());
  }
  return ReadUntil(0, "Page.loadEventFired", deadline).status();
}

Result<json> Browser::Evaluate(const std::string& expression, std::chrono::milliseconds timeout) {
  KICKOFF_ASSIGN_OR_RETURN(
      json r,
      Call("Runtime.evaluate",
           {{"expression", expression}, {"awaitPromise", true}, {"returnByValue", true}}, timeout));
  if (r.contains("exceptionDetails")) {
    const json& d = r["exceptionDetails"];
    std::string what = d.value("text", "");
    if (d.contains("exception")) {
      what += " " + d["exception"].value("description", "");
    }
    return Status::InvalidArgument(expression + ": " + what);
  }
  const json& v = r.value("result", json::object());
  return v.contains("value") ? v["value"] : json();
}

Status Browser::WaitFor(const std::string& expression, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  json last;
  while (Clock::now() < deadline) {
    Result<json> v =
        Evaluate("(() => { try { return " + expression + "; } catch (e) { return null; } })()");
    if (v.ok()) {
      last = *v;
      if (!last.is_null() && last != false && last != 0 && last != "") {
        return Status::Ok();
      }
    }
    // Events keep arriving while waiting (and problems are noted).
    (void)ReadUntil(0, "kickoff.never", Clock::now() + std::chrono::milliseconds(50));
  }
  return Status::Unavailable("not true within the time: " + expression +
                             " (last value: " + last.dump() + ")");
}

Status Browser::Screenshot(const std::string& png_path) {
  // The whole page, not only what the window shows.
  KICKOFF_ASSIGN_OR_RETURN(json metrics, Call("Page.getLayoutMetrics"));
  const json size = metrics.value("cssContentSize", json::object());
  json params = {{"format", "png"}};
  if (size.contains("width") && size.contains("height")) {
    params["captureBeyondViewport"] = true;
    params["clip"] = {{"x", 0},
                      {"y", 0},
                      {"width", size["width"]},
                      {"height", std::min(size["height"].get<double>(), 4000.0)},
                      {"scale", 1}};
  }
  KICKOFF_ASSIGN_OR_RETURN(json r, Call("Page.captureScreenshot", params));
  std::ofstream f(png_path, std::ios::binary | std::ios::trunc);
  f << Base64Decode(r.value("data", ""));
  return f ? Status::Ok() : Status::IoError("cannot write " + png_path);
}

Status Browser::PressKey(const std::string& key) {
  const std::string code = key == " " ? "Space" : key;
  for (const char* type : {"keyDown", "keyUp"}) {
    json p = {{"type", type}, {"key", key}, {"code", code}};
    if (key == " " && std::string(type) == "keyDown") {
      p["text"] = " ";
    }
    const int vk = key == " " ? 32 : key == "ArrowLeft" ? 37 : key == "ArrowRight" ? 39 : 0;
    if (vk != 0) {
      p["windowsVirtualKeyCode"] = vk;
    }
    KICKOFF_RETURN_IF_ERROR(Call("Input.dispatchKeyEvent", p).status());
  }
  return Status::Ok();
}

}  // namespace kickoff::testing
