// Daemon: a kickoffd for tests, on a data directory, listening on a free
// loopback port (read back from DATA/kickoffd.addr), with a short lease;
// `args` are more flags for it (--artifact-root DIR).
// DemoBody: the demo Table 3 batch on minisim as a submission body.
#ifndef KICKOFF_TESTS_SUPPORT_DAEMON_H_
#define KICKOFF_TESTS_SUPPORT_DAEMON_H_

#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/api_commands.h"
#include "client/api_client.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {

class Daemon {
 public:
  explicit Daemon(const std::string& data, int lease_seconds = 2,
                  std::vector<std::string> prefix = {}, std::vector<std::string> args = {})
      : data_(data) {
    std::filesystem::remove(data + "/kickoffd.addr");
    std::vector<std::string> argv = std::move(prefix);
    argv.insert(argv.end(), {BinaryPath("kickoffd"), "--data", data, "--listen", "127.0.0.1:0",
                             "--lease-seconds", std::to_string(lease_seconds)});
    argv.insert(argv.end(), args.begin(), args.end());
    proc_ = std::make_unique<Subprocess>(argv, "", data + ".out", data + ".err");
    WaitFor([&] { return std::filesystem::exists(data + "/kickoffd.addr") || !proc_->Running(); },
            std::chrono::seconds(10));
  }
  client::Endpoint Endpoint(bool with_token = true) const {
    std::string addr;
    std::ifstream(data_ + "/kickoffd.addr") >> addr;
    client::Endpoint e = *client::Endpoint::Parse(addr);
    if (with_token) {
      std::ifstream(data_ + "/token") >> e.token;
    }
    return e;
  }
  Subprocess& proc() { return *proc_; }
  // What it wrote to stdout (its log lines) and stderr.
  std::string log() const {
    std::string all;
    for (const char* ext : {".out", ".err"}) {
      std::ifstream in(data_ + ext);
      all.append(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    return all;
  }

 private:
  std::string data_;
  std::unique_ptr<Subprocess> proc_;
};

inline nlohmann::json DemoBody(int rounds = 3) {
  cli::SubmitFlags f{SourcePath("configs/matchups/demo.json"),
                     SourcePath("configs/teams/minisim.json"),
                     SourcePath("configs/servers/minisim.json"), "test"};
  nlohmann::json body = *cli::BuildSubmitBody(f);
  for (auto& m : body["spec"]["matchups"]) {
    m["rounds"] = rounds;
  }
  return body;
}

}  // namespace kickoff::testing

#endif  // KICKOFF_TESTS_SUPPORT_DAEMON_H_
