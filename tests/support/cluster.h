// Cluster: a kickoffd process on loopback with a private data directory, and
// kickoff-worker processes against it, for end-to-end tests. Every process
// is killed when the Cluster dies.
#ifndef KICKOFF_TESTS_SUPPORT_CLUSTER_H_
#define KICKOFF_TESTS_SUPPORT_CLUSTER_H_

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "cli/api_commands.h"
#include "client/api_client.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {

class Cluster {
 public:
  using json = nlohmann::json;

  // prefix: a command the daemon runs under (e.g. prlimit), empty for none.
  // host: the address it listens on; other than loopback it gets a token file.
  // daemon_args: more flags for kickoffd (e.g. --artifact-root DIR).
  explicit Cluster(int lease_seconds, std::vector<std::string> prefix = {},
                   std::string host = "127.0.0.1", std::vector<std::string> daemon_args = {})
      : lease_seconds_(lease_seconds),
        prefix_(std::move(prefix)),
        host_(std::move(host)),
        daemon_args_(std::move(daemon_args)) {
    // Port blocks of its own (40000-59999), apart from other tests' servers.
    static int next = 0;
    port_first_ = 40000 + static_cast<int>((getpid() * 7 + next++) % 50) * 400;
    token_file_ = dir_.File("data/token");
    if (host_.rfind("127.", 0) != 0) {
      token_file_ = dir_.Write("token", "kickoff-test-token-" + std::to_string(getpid()) + "\n");
      ::chmod(token_file_.c_str(), 0600);  // kickoffd refuses a token file others can read
    }
    StartDaemon(host_ + ":0");
  }

  // SIGKILL of the daemon, then (Restart) a new one on the same data and port
  // (any port when none started listening: the first start died).
  void KillDaemon() {
    daemon_->Signal(SIGKILL);
    daemon_->Wait(std::chrono::seconds(10));
  }
  void RestartDaemon() { StartDaemon(host_ + ":" + std::to_string(port_)); }
  // Whether the daemon last started is listening (false: it died starting).
  bool DaemonListening() const { return !url_.empty(); }
  // Environment entries for the processes started from now on (e.g.
  // KICKOFF_FAILPOINTS, "" to disarm what the test's own environment arms).
  void SetEnv(std::map<std::string, std::string> env) { env_ = std::move(env); }
  Subprocess& daemon() { return *daemon_; }
  // A worker against the daemon, or against `url` (a proxy in front of it),
  // with `extra` flags after the usual ones, under `prefix` (a command such as
  // ip netns exec) when given.
  Subprocess& StartWorker(const std::string& name, int slots, const std::string& url = "",
                          const std::vector<std::string>& extra = {},
                          const std::vector<std::string>& prefix = {}) {
    std::vector<std::string> argv = prefix;
    argv.insert(argv.end(),
                {BinaryPath("kickoff-worker"), "--coordinator", url.empty() ? url_ : url,
                 "--token-file", token_file_, "--slots", std::to_string(slots), "--work-dir",
                 dir_.File("work"), "--name", name, "--ports", std::to_string(port_first_),
                 "--ports-end", std::to_string(port_first_ + 400)});
    if (std::find(extra.begin(), extra.end(), "--min-free-mb") == extra.end()) {
      argv.insert(argv.end(), {"--min-free-mb", "64"});  // tests need little disk
    }
    argv.insert(argv.end(), extra.begin(), extra.end());
    std::map<std::string, std::string> env = env_;
    env["TMPDIR"] = dir_.path();
    const std::string n = name + (worker_starts_[name]++ == 0
                                      ? ""
                                      : "." + std::to_string(worker_starts_[name]));  // w1.2.err
    workers_.push_back(
        std::make_unique<Subprocess>(argv, "", dir_.File(n + ".out"), dir_.File(n + ".err"), env));
    return *workers_.back();
  }
  // The port blocks this cluster's workers use: [first, first + 400).
  int port_first() const { return port_first_; }

  // The demo batch cut to `pairings` pairings of `rounds` rounds; extra is
  // merged into its spec.
  int64_t Submit(int rounds, int half_time, const json& extra = json::object(), int pairings = 2) {
    cli::SubmitFlags f{SourcePath("configs/matchups/demo.json"),
                       SourcePath("configs/teams/minisim.json"),
                       SourcePath("configs/servers/minisim.json"), ""};
    json body = *cli::BuildSubmitBody(f);
    json mus = json::array();
    for (int i = 0; i < pairings; ++i) {
      json m = body["spec"]["matchups"][static_cast<size_t>(i)];
      m["rounds"] = rounds;
      mus.push_back(m);
    }
    body["spec"]["matchups"] = mus;
    if (pairings < 2) {
      body["spec"].erase("report");  // its candidate would have no matches
    }
    body["spec"]["server"]["options"] = {{"server::half_time", half_time}};
    body["spec"].update(extra);
    client::ApiClient api(endpoint_);
    auto r = api.Call("POST", "/v1/batches", body);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() ? (*r)["id"].get<int64_t>() : 0;
  }

  // Submits spec (a batch's JSON) with the registry and profile files given,
  // as `kickoff submit` builds it.
  int64_t SubmitWith(const json& spec, const std::string& teams, const std::string& server) {
    const std::string path =
        dir_.Write("spec-" + std::to_string(submitted_++) + ".json", spec.dump());
    auto body = cli::BuildSubmitBody(cli::SubmitFlags{path, teams, server, ""});
    EXPECT_TRUE(body.ok()) << body.status().ToString();
    if (!body.ok()) {
      return 0;
    }
    client::ApiClient api(endpoint_);
    auto r = api.Call("POST", "/v1/batches", *body);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() ? (*r)["id"].get<int64_t>() : 0;
  }

  // Submits a whole spec with the minisim registry and profile.
  int64_t SubmitSpec(const json& spec) {
    cli::SubmitFlags f{SourcePath("configs/matchups/demo.json"),
                       SourcePath("configs/teams/minisim.json"),
                       SourcePath("configs/servers/minisim.json"), ""};
    json body = *cli::BuildSubmitBody(f);
    body["spec"] = spec;
    client::ApiClient api(endpoint_);
    auto r = api.Call("POST", "/v1/batches", body);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() ? (*r)["id"].get<int64_t>() : 0;
  }

  client::ApiClient Api() const { return client::ApiClient(endpoint_); }

  json Show(int64_t batch) {
    client::ApiClient api(endpoint_);
    auto r = api.Call("GET", "/v1/batches/" + std::to_string(batch));
    return r.ok() ? *r : json();
  }
  json Results(int64_t batch) {
    client::ApiClient api(endpoint_);
    auto r = api.Call("GET", "/v1/batches/" + std::to_string(batch) + "/results");
    return r.ok() ? *r : json();
  }
  bool WaitFinished(int64_t batch, std::chrono::seconds t) {
    return WaitFor([&] { return Show(batch).value("state", "") == "finished"; }, t);
  }
  // Processes that run with RCSS_CONF_DIR inside dir: those of matches run from there.
  static std::vector<pid_t> MatchPidsUnder(const std::string& dir) {
    return ProcessesMentioning("RCSS_CONF_DIR=" + dir);
  }
  static int MatchProcessesUnder(const std::string& dir) {
    return static_cast<int>(MatchPidsUnder(dir).size());
  }
  json Get(const std::string& target) {
    client::ApiClient api(endpoint_);
    auto r = api.Call("GET", target);
    EXPECT_TRUE(r.ok()) << target << ": " << r.status().ToString();
    return r.ok() ? *r : json();
  }
  Status Download(const std::string& target, const std::string& path) {
    client::ApiClient api(endpoint_);
    return api.Download(target, path);
  }
  const client::Endpoint& endpoint() const { return endpoint_; }
  const TempDir& dir() const { return dir_; }
  const std::string& url() const { return url_; }
  const std::string& token_file() const { return token_file_; }

 private:
  void StartDaemon(const std::string& listen) {
    std::filesystem::remove(dir_.File("data/kickoffd.addr"));
    std::vector<std::string> argv = prefix_;
    for (const std::string& a :
         {BinaryPath("kickoffd"), std::string("--data"), dir_.File("data"), std::string("--listen"),
          listen, std::string("--lease-seconds"), std::to_string(lease_seconds_)}) {
      argv.push_back(a);
    }
    if (token_file_ != dir_.File("data/token")) {
      argv.insert(argv.end(), {"--token-file", token_file_});
    }
    argv.insert(argv.end(), daemon_args_.begin(), daemon_args_.end());
    const std::string n =
        starts_++ == 0 ? "" : "." + std::to_string(starts_);  // kickoffd.err, kickoffd.2.err, ...
    daemon_ = std::make_unique<Subprocess>(argv, "", dir_.File("kickoffd" + n + ".out"),
                                           dir_.File("kickoffd" + n + ".err"), env_);
    WaitFor(
        [&] {
          return std::filesystem::exists(dir_.File("data/kickoffd.addr")) || !daemon_->Running();
        },
        std::chrono::seconds(30));
    std::string addr;
    std::ifstream(dir_.File("data/kickoffd.addr")) >> addr;
    if (addr.empty()) {
      url_.clear();  // it died before it listened
      return;
    }
    url_ = "http://" + addr;
    endpoint_ = *client::Endpoint::Parse(addr);
    port_ = endpoint_.port;
    std::ifstream(token_file_) >> endpoint_.token;
  }

  TempDir dir_;
  int lease_seconds_;
  std::vector<std::string> prefix_;
  std::string host_;
  std::vector<std::string> daemon_args_;
  std::string token_file_;
  int starts_ = 0;
  int port_ = 0;  // the port it listened on, 0 (any) until it did
  std::map<std::string, int> worker_starts_;
  std::map<std::string, std::string> env_;
  int submitted_ = 0;
  int port_first_ = 40000;
  std::string url_;
  client::Endpoint endpoint_;
  std::unique_ptr<Subprocess> daemon_;
  std::vector<std::unique_ptr<Subprocess>> workers_;
};

// What a shared artifact root (--artifact-root) holds: "*.part" files left
// over, and the attempt directories of each task ("b1/t3" -> attempt ids).
struct SharedRootFiles {
  int parts = 0;
  std::map<std::string, std::set<std::string>> attempts;
};
inline SharedRootFiles SharedRootContents(const std::string& root) {
  namespace fs = std::filesystem;
  SharedRootFiles out;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(root, ec);
       it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const fs::path rel = fs::relative(it->path(), root);
    out.parts += it->path().extension() == ".part" ? 1 : 0;
    if (std::distance(rel.begin(), rel.end()) == 3) {
      auto part = rel.begin();
      const std::string b = (part++)->string();
      const std::string t = (part++)->string();
      out.attempts[b + "/" + t].insert(part->string());
    }
  }
  return out;
}

// Exactly one result per match of the batch, every one completed.
inline void ExpectOneCompletedResultPerMatch(const nlohmann::json& results, size_t matches) {
  ASSERT_EQ(results["matches"].size(), matches);
  std::set<int64_t> indices;
  for (const nlohmann::json& m : results["matches"]) {
    indices.insert(m["index"].get<int64_t>());
    EXPECT_EQ(m.value("outcome", ""), "completed") << m.dump();
    EXPECT_EQ(m["state"], "done") << m.dump();
  }
  EXPECT_EQ(indices.size(), matches);
}

}  // namespace kickoff::testing

#endif  // KICKOFF_TESTS_SUPPORT_CLUSTER_H_
