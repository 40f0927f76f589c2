// Daemon: a coordinator serving a data directory, as kickoffd and the one
// `kickoff run` embeds both start it: the directory locked (data_lock.h),
// the token (DIR/token, created, or a file given), the Coordinator, the HTTP
// server, and DIR/kickoffd.addr (HOST:PORT, written atomically) for the CLI
// to find it. Stopping removes the address file.
#ifndef KICKOFF_ORCHESTRATOR_DAEMON_H_
#define KICKOFF_ORCHESTRATOR_DAEMON_H_

#include <boost/asio/io_context.hpp>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "core/status.h"
#include "orchestrator/coordinator.h"
#include "orchestrator/data_lock.h"
#include "orchestrator/http_server.h"

namespace kickoff::orchestrator {

struct DaemonOptions {
  std::string data_dir;
  std::string host = "127.0.0.1";
  uint16_t port = 0;       // 0 picks one
  std::string token_file;  // "" = DIR/token, created when missing
  CoordinatorOptions coordinator;
  BatchReporter reporter;  // GET /v1/batches/B/report; none: 404
  // Browsers reach it through a TLS proxy: the dashboard's session cookie
  // is Secure (UiAccessOptions::secure_cookie).
  bool behind_tls = false;
};

class Daemon {
 public:
  // FailedPrecondition when another coordinator holds the directory,
  // InvalidArgument for a token file it refuses, else why it cannot start.
  static Result<std::unique_ptr<Daemon>> Start(const DaemonOptions& options);
  ~Daemon();  // Stop(), then the address file goes
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // Serves on this thread until Stop().
  void Run();
  // Serves on a thread of its own until Stop() or the end of the Daemon.
  void RunInBackground();
  // Thread-safe.
  void Stop();

  boost::asio::io_context& io() { return io_; }
  uint16_t port() const { return server_->port(); }
  const std::string& token() const { return token_; }
  // HOST:PORT as written to the address file.
  const std::string& address() const { return address_; }

 private:
  Daemon() = default;

  DataDir dir_{""};
  std::unique_ptr<DataDirLock> lock_;
  std::string token_;
  std::unique_ptr<Coordinator> coordinator_;
  boost::asio::io_context io_;
  std::unique_ptr<HttpServer> server_;
  std::string address_;
  std::thread thread_;
};

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_DAEMON_H_
