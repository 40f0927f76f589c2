#include "core/failpoint.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <map>
#include <mutex>
#include <thread>

namespace kickoff::failpoint {
namespace {

struct State {
  std::mutex mu;
  std::map<std::string, Arming, std::less<>> armed;
  std::map<std::string, int64_t, std::less<>> hits;
};

State& Get() {
  static State* s = new State();  // never destroyed: failpoints fire during exit too
  return *s;
}

void WriteStderr(const std::string& line) {
  const char* p = line.data();
  size_t left = line.size();
  while (left > 0) {
    const ssize_t n = ::write(STDERR_FILENO, p, left);
    if (n <= 0) {
      return;
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
}

void LoadEnvironment() {
  const char* env = std::getenv("KICKOFF_FAILPOINTS");
  if (env == nullptr || *env == '\0') {
    return;
  }
  Result<std::vector<std::pair<std::string, Arming>>> parsed = ParseSpec(env);
  if (!parsed.ok()) {
    WriteStderr("KICKOFF_FAILPOINTS: " + parsed.status().message() + "\n");
    std::_Exit(2);  // a test that meant to inject a fault must not run without it
  }
  State& s = Get();
  std::lock_guard<std::mutex> lock(s.mu);
  for (auto& [name, arming] : *parsed) {
    s.armed[name] = arming;
  }
  g_armed.store(!s.armed.empty());
}

Result<int64_t> ParseCount(std::string_view text, std::string_view entry) {
  if (text.empty() || text.size() > 9) {
    return Status::InvalidArgument("\"" + std::string(entry) + "\": expected a number");
  }
  int64_t v = 0;
  for (char c : text) {
    if (c < '0' || c > '9') {
      return Status::InvalidArgument("\"" + std::string(entry) + "\": expected a number");
    }
    v = v * 10 + (c - '0');
  }
  return v;
}

Result<std::pair<std::string, Arming>> ParseEntry(std::string_view entry) {
  const size_t eq = entry.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    return Status::InvalidArgument("\"" + std::string(entry) + "\": expected NAME=ACTION");
  }
  std::string_view action = entry.substr(eq + 1);
  Arming a;
  if (const size_t at = action.find('@'); at != std::string_view::npos) {
    KICKOFF_ASSIGN_OR_RETURN(a.nth, ParseCount(action.substr(at + 1), entry));
    if (a.nth < 1) {
      return Status::InvalidArgument("\"" + std::string(entry) + "\": @N counts from 1");
    }
    action = action.substr(0, at);
  }
  if (action == "crash") {
    a.action = Action::kCrash;
  } else if (action == "error") {
    a.action = Action::kError;
  } else if (action.rfind("stall:", 0) == 0) {
    a.action = Action::kStall;
    KICKOFF_ASSIGN_OR_RETURN(a.stall_ms, ParseCount(action.substr(6), entry));
  } else {
    return Status::InvalidArgument("\"" + std::string(entry) +
                                   "\": the action is crash, error or stall:MS");
  }
  return std::make_pair(std::string(entry.substr(0, eq)), a);
}

}  // namespace

std::atomic<bool> g_armed{false};

bool Armable() {
#ifdef KICKOFF_FAILPOINTS
  return true;
#else
  return false;
#endif
}

Result<std::vector<std::pair<std::string, Arming>>> ParseSpec(std::string_view spec) {
  std::vector<std::pair<std::string, Arming>> out;
  while (!spec.empty()) {
    const size_t comma = spec.find(',');
    const std::string_view entry = spec.substr(0, comma);
    if (!entry.empty()) {
      KICKOFF_ASSIGN_OR_RETURN(auto e, ParseEntry(entry));
      out.push_back(std::move(e));
    }
    spec = comma == std::string_view::npos ? std::string_view() : spec.substr(comma + 1);
  }
  return out;
}

Status Arm(const std::string& name, Arming arming) {
  if (!Armable()) {
    return Status::FailedPrecondition(
        "failpoints cannot be armed in this build "
        "(configure with -DKICKOFF_FAILPOINTS=ON)");
  }
  State& s = Get();
  std::lock_guard<std::mutex> lock(s.mu);
  s.armed[name] = arming;
  g_armed.store(true);
  return Status::Ok();
}

void DisarmAll() {
  State& s = Get();
  std::lock_guard<std::mutex> lock(s.mu);
  s.armed.clear();
  s.hits.clear();
  g_armed.store(false);
}

int64_t Hits(const std::string& name) {
  State& s = Get();
  std::lock_guard<std::mutex> lock(s.mu);
  auto it = s.hits.find(name);
  return it == s.hits.end() ? 0 : it->second;
}

Status Hit(const char* name) {
  Arming fire;
  {
    State& s = Get();
    std::lock_guard<std::mutex> lock(s.mu);
    const int64_t n = ++s.hits[name];
    auto it = s.armed.find(std::string_view(name));
    if (it == s.armed.end() || it->second.nth != n) {
      return Status::Ok();
    }
    fire = it->second;
  }
  switch (fire.action) {
    case Action::kCrash:
      WriteStderr(std::string("failpoint ") + name + ": crash\n");
      ::kill(::getpid(), SIGKILL);
      std::_Exit(137);  // not reached
    case Action::kError:
      WriteStderr(std::string("failpoint ") + name + ": error\n");
      return Status::IoError(std::string("failpoint ") + name + ": injected I/O error");
    case Action::kStall:
      WriteStderr(std::string("failpoint ") + name + ": stall\n");
      std::this_thread::sleep_for(std::chrono::milliseconds(fire.stall_ms));
      return Status::Ok();
  }
  return Status::Ok();
}

#ifdef KICKOFF_FAILPOINTS
namespace {
// Read when the program starts, before main().
[[maybe_unused]] const bool g_environment_read = (LoadEnvironment(), true);
}  // namespace
#endif

}  // namespace kickoff::failpoint
