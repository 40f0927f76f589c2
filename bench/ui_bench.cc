// The dashboard's figures in headless Chromium (tests/support/browser.h)
// against kickoffd from the build tree:
//
//   ui.batch_page_10000_ms    opening the page of a finished 10,000-match
//                             batch until the frame with its cards,
//                             reports, plots and results table (the rows in
//                             view: ui/table.js) is drawn (median of 3;
//                             target 1000)
//   ui.first_frame_ms         opening a full real match (../shared/data,
//                             rcssserver 19, 6,000 cycles) until the replay
//                             has drawn its first frame (median of 3;
//                             target 2000)
//   ui.replay_loaded_ms       ... until the whole log is read
//   ui.replay_fps_1x          frames drawn per second while it plays at 1x
//                             for 10 s (target 60), and the fewest in any
//                             second of it (never below 30)
//
// The batch is written in this process first (the Coordinator, no HTTP):
// each result with a provenance the size of a real one. Set UI_BENCH_MATCHES
// for another size.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>
#include <vector>

#include "client/api_client.h"
#include "client/coordinator_api.h"
#include "core/strict_json.h"
#include "orchestrator/coordinator.h"
#include "tests/support/browser.h"
#include "tests/support/stored_match.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace {

using nlohmann::json;
using namespace std::chrono_literals;
namespace fs = std::filesystem;
namespace kt = kickoff::testing;

int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

json Body(const json& spec) {
  auto read = [](const std::string& rel) {
    return *kickoff::ReadStrictJsonFile(kt::SourcePath(rel));
  };
  return {{"spec", spec},
          {"teams", read("configs/teams/minisim.json")},
          {"server", read("configs/servers/minisim.json")}};
}

// A provenance shaped like a real match's (argv, five programs a side with
// their hashes, CPU, seeds): about 2 KB.
json Provenance(std::mt19937& rng) {
  json programs = json::array();
  for (int i = 0; i < 5; ++i) {
    programs.push_back({{"path", "/opt/teams/helios-base/sample_player" + std::to_string(i)},
                        {"sha256", std::string(64, "0123456789abcdef"[rng() % 16])}});
  }
  json server_argv = json::array({"rcssserver"});
  for (int i = 0; i < 24; ++i) {
    server_argv.push_back("server::option_" + std::to_string(i) + "=" +
                          std::to_string(rng() % 1000));
  }
  return {
      {"server_version", "rcssserver-19.0.0"},
      {"seeds", json::array({"Simulator Random Seed: " + std::to_string(rng())})},
      {"argv",
       {{"server", server_argv},
        {"left", json::array({"./start.sh", "-h", "127.0.0.1", "-p", "53600", "-t", "LEFT"})},
        {"right", json::array({"./start.sh", "-h", "127.0.0.1", "-p", "53600", "-t", "RIGHT"})}}},
      {"programs", {{"left", programs}, {"right", programs}}},
      {"cpu_seconds", {{"left", 7.3}, {"right", 7.7}, {"server", 2.9}}},
      {"worker", "bench-" + std::to_string(rng() % 64)},
      {"host", "node" + std::to_string(rng() % 1000)},
      {"port", 53600}};
}

// A finished batch of `matches` matches (the demo's first two pairings) and
// a queued one of one match for the real log; their ids.
std::pair<int64_t, int64_t> Prepare(const std::string& data, int64_t matches) {
  auto c = kickoff::orchestrator::Coordinator::Open(data, {});
  if (!c.ok()) {
    std::fprintf(stderr, "ui_bench: %s\n", c.status().ToString().c_str());
    std::exit(1);
  }
  json spec = *kickoff::ReadStrictJsonFile(kt::SourcePath("configs/matchups/demo.json"));
  spec["name"] = "ui-bench";
  spec["matchups"] = json::array({spec["matchups"][0], spec["matchups"][1]});
  for (json& m : spec["matchups"]) {
    m["rounds"] = matches / 4;
  }
  const int64_t big = (*(*c)->Submit(Body(spec), NowMs()))["id"].get<int64_t>();
  std::mt19937 rng(7);
  int64_t done = 0;
  while (true) {
    auto lease = (*c)->Lease({{"worker", "bench"}, {"kinds", {"match"}}, {"slots", 256}}, NowMs());
    if (!lease.ok() || (*lease)["tasks"].empty()) {
      break;
    }
    for (const json& t : (*lease)["tasks"]) {
      json result = {{"outcome", "completed"},
                     {"left_score", static_cast<int>(rng() % 5)},
                     {"right_score", static_cast<int>(rng() % 4)},
                     {"validity", {{"present_at_end", {11, 11}}, {"time_over", true}}},
                     {"timings", {{"spawn_ms", 300}, {"kick_off_ms", 2100}, {"end_ms", 64000}}},
                     {"provenance", Provenance(rng)}};
      auto r = (*c)->Complete(
          t["id"].get<int64_t>(),
          {{"attempt_id", t["attempt_id"]}, {"success", true}, {"result", result}}, NowMs());
      done += r.ok() ? 1 : 0;
    }
  }
  const int64_t one = (*(*c)->Submit(Body(kt::OneMatchSpec()), NowMs()))["id"].get<int64_t>();
  std::fprintf(stderr, "ui_bench: batch %lld has %lld completed matches\n",
               static_cast<long long>(big), static_cast<long long>(done));
  return {big, one};
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? -1 : v[v.size() / 2];
}

double Number(kt::Browser& b, const std::string& expression) {
  auto v = b.Evaluate(expression);
  return v.ok() && v->is_number() ? v->get<double>() : -1;
}

// The batch page: kickoffd's routes alone, then the page opened three times.
void MeasureBatchPage(kt::Browser& b, kickoff::client::ApiClient& http, const std::string& url,
                      int64_t batch, int64_t matches) {
  for (const std::string route : {"/results?brief=1", "/results", "/report", ""}) {
    const auto t0 = std::chrono::steady_clock::now();
    auto r = http.Call("GET", "/v1/batches/" + std::to_string(batch) + route);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf("ui.batch_route_ms: GET /v1/batches/B%s %.0f ms (%zu bytes)\n", route.c_str(), ms,
                r.ok() ? r->dump().size() : 0);
  }
  std::vector<double> page;
  for (int i = 0; i < 3; ++i) {
    (void)b.Navigate("about:blank");  // the time is the page's own, not the unloading of the last
    (void)b.Navigate(url + "/ui/batches/" + std::to_string(batch));
    if (b.WaitFor("window.kickoffBatch && window.kickoffBatch.rows === " + std::to_string(matches),
                  60s)
            .ok()) {
      page.push_back(Number(b, "window.kickoffBatch.renderedMs"));
    }
  }
  // Where the last opening's time went: each request's start and end, since the page opened.
  auto timeline = b.Evaluate(
      "performance.getEntriesByType('resource').filter(e => e.name.includes('/v1/') || "
      "e.name.includes('/ui/')).map(e => "
      "e.name.replace(/^http:[^/]*\\/\\/[^/]*/, '') + ' ' + Math.round(e.startTime) + '-' + "
      "Math.round(e.responseEnd) + ' ms').join('; ')");
  std::printf("ui.batch_page_timeline: %s; drawn at %.0f ms\n",
              timeline.ok() ? timeline->get<std::string>().c_str() : "?",
              Number(b, "window.kickoffBatch.renderedMs"));
  std::printf("ui.batch_page_%lld_ms: %.0f ms (median of %zu, max %.0f; target 1000)\n",
              static_cast<long long>(matches), Median(page), page.size(),
              page.empty() ? -1.0 : *std::max_element(page.begin(), page.end()));
}

// The replay of the real log: first frame and whole log three times, then
// 10 s of playing at 1x. False when it cannot be stored.
bool MeasureReplay(kt::Browser& b, const kickoff::client::Endpoint& endpoint,
                   const std::string& url, int64_t batch, const std::string& log) {
  kickoff::client::HttpCoordinator api(endpoint);
  auto task = kt::StoreLog(api, batch, log);
  if (!task.ok()) {
    std::printf("ui: error %s\n", task.status().ToString().c_str());
    return false;
  }
  std::vector<double> first, loaded;
  for (int i = 0; i < 3; ++i) {
    (void)b.Navigate("about:blank");
    (void)b.Navigate(url + "/ui/matches/" + std::to_string(*task));
    if (b.WaitFor("window.kickoffReplay && window.kickoffReplay.loadedMs !== undefined && "
                  "window.kickoffReplay.firstDrawMs !== undefined",
                  60s)
            .ok()) {
      first.push_back(Number(b, "window.kickoffReplay.firstDrawMs"));
      loaded.push_back(Number(b, "window.kickoffReplay.loadedMs"));
    }
  }
  const double frames = Number(b, "window.kickoffReplay.log.frames.length");
  std::printf(
      "ui.first_frame_ms: %.0f ms (median of %zu, a %.1f MB log of %.0f shows; target 2000)\n",
      Median(first), first.size(), static_cast<double>(fs::file_size(log)) / 1e6, frames);
  std::printf("ui.replay_loaded_ms: %.0f ms (median of %zu)\n", Median(loaded), loaded.size());
  (void)b.PressKey(" ");
  std::this_thread::sleep_for(10s);
  std::printf(
      "ui.replay_fps_1x: %.1f frames/s (fewest in a second %.1f; target 60, never below 30; "
      "%.0f shows played)\n",
      Number(b, "window.kickoffReplay.fps.value"), Number(b, "window.kickoffReplay.fps.min ?? -1"),
      Number(b, "window.kickoffReplay.pos"));
  return true;
}

}  // namespace

int main() {
  kt::TempDir dir;
  const std::string data = dir.File("data");
  const char* size = std::getenv("UI_BENCH_MATCHES");
  const int64_t matches = size != nullptr ? std::atoll(size) : 10000;
  const auto [big, one] = Prepare(data, matches);

  kt::Subprocess kickoffd({KICKOFF_KICKOFFD, "--data", data, "--listen", "127.0.0.1:0"}, "",
                          dir.File("kickoffd.out"), dir.File("kickoffd.err"));
  for (int i = 0; i < 100 && !fs::exists(data + "/kickoffd.addr"); ++i) {
    std::this_thread::sleep_for(100ms);
  }
  std::string addr, token;
  std::ifstream(data + "/kickoffd.addr") >> addr;
  std::ifstream(data + "/token") >> token;
  auto endpoint = kickoff::client::Endpoint::Parse(addr);
  if (addr.empty() || !endpoint.ok()) {
    std::printf("ui: error kickoffd did not start\n");
    return 1;
  }
  endpoint->token = token;
  const std::string url = "http://" + addr;

  auto browser = kt::Browser::Launch(dir.path());
  if (!browser.ok()) {
    std::printf("ui: error %s\n", browser.status().ToString().c_str());
    return 1;
  }
  kt::Browser& b = **browser;
  kickoff::client::ApiClient http(*endpoint);
  auto code = http.Call("POST", "/v1/ui/codes", json::object());
  if (!code.ok() ||
      !b.Navigate(url + "/ui/login?code=" + (*code)["code"].get<std::string>()).ok()) {
    std::printf("ui: error cannot log in\n");
    return 1;
  }
  MeasureBatchPage(b, http, url, big, matches);
  const std::string log = kt::SharedData("20261214023140-LEFT_1-vs-RIGHT_4.rcg.gz");
  if (!fs::exists(log)) {
    std::printf("ui.first_frame_ms: skipped (no real log at %s)\n", log.c_str());
    return 0;
  }
  return MeasureReplay(b, *endpoint, url, one, log) ? 0 : 1;
}
