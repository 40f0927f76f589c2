// InProcessDaemon: kickoffd's coordinator and HTTP server on their own thread
// in a benchmark's process (as `kickoff run` embeds them), on a private data
// directory under $TMPDIR that is removed at the end.
#ifndef KICKOFF_BENCH_IN_PROCESS_DAEMON_H_
#define KICKOFF_BENCH_IN_PROCESS_DAEMON_H_

#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "client/api_client.h"
#include "core/clock.h"
#include "core/strict_json.h"
#include "orchestrator/coordinator.h"
#include "orchestrator/http_server.h"

namespace kickoff::bench {

// A file of the source tree, parsed.
inline nlohmann::json SourceJson(const std::string& relative) {
  return *ReadStrictJsonFile(std::string(KICKOFF_SOURCE_DIR) + "/" + relative);
}

class InProcessDaemon {
 public:
  explicit InProcessDaemon(const std::string& tag)
      : dir_(std::filesystem::temp_directory_path() /
             ("kickoff-" + tag + "-" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(dir_);
    coordinator_ = std::move(orchestrator::Coordinator::Open(dir_.string(), {})).value();
    server_ = std::make_unique<orchestrator::HttpServer>(io_, *coordinator_, "bench-token", NowMs);
    (void)server_->Listen("127.0.0.1", 0);
    server_->Start();
    thread_ = std::thread([this] { io_.run(); });
  }
  ~InProcessDaemon() {
    boost::asio::post(io_, [this] {
      server_->Stop();
      io_.stop();
    });
    thread_.join();
    server_.reset();
    coordinator_.reset();
    std::filesystem::remove_all(dir_);
  }
  InProcessDaemon(const InProcessDaemon&) = delete;
  InProcessDaemon& operator=(const InProcessDaemon&) = delete;

  client::Endpoint endpoint() const {
    client::Endpoint e;
    e.port = server_->port();
    e.token = "bench-token";
    return e;
  }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  boost::asio::io_context io_;
  std::unique_ptr<orchestrator::Coordinator> coordinator_;
  std::unique_ptr<orchestrator::HttpServer> server_;
  std::thread thread_;
};

}  // namespace kickoff::bench

#endif  // KICKOFF_BENCH_IN_PROCESS_DAEMON_H_
