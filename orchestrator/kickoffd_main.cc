// kickoffd: the coordinator daemon. Thin: flags, the token, the coordinator,
// the HTTP server, signals. Exit 0 after SIGTERM/SIGINT, 2 on bad flags, a
// token file it refuses or a data directory another coordinator holds, 1
// when it cannot start.
#include <boost/asio.hpp>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "core/batch_spec.h"
#include "core/clock.h"
#include "orchestrator/coordinator.h"
#include "orchestrator/data_lock.h"
#include "orchestrator/http_server.h"
#include "orchestrator/token.h"

namespace {

bool IsLoopback(const std::string& host) {
  boost::system::error_code ec;
  auto a = boost::asio::ip::make_address(host, ec);
  return !ec && a.is_loopback();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"kickoffd: the kickoff coordinator"};
  std::string data_dir;
  std::string listen = "127.0.0.1:7700";
  std::string token_file;
  int64_t lease_seconds = 60;
  int64_t max_batch_matches = kickoff::orchestrator::CoordinatorOptions{}.max_batch_matches;
  app.add_option("--data", data_dir, "Data directory (kickoff.db, artifacts/)")->required();
  app.add_option("--listen", listen, "HOST:PORT to listen on (port 0 picks one)");
  app.add_option("--token-file", token_file, "File holding the bearer token (default: DATA/token, created)");
  app.add_option("--lease-seconds", lease_seconds, "Lease length; heartbeats renew it")->check(CLI::Range(2, 86400));
  app.add_option("--max-batch-matches", max_batch_matches,
                 "Largest batch taken in one submission (it is stored while other requests wait)")
      ->check(CLI::Range(int64_t{1}, kickoff::kMaxBatchMatches));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  auto colon = listen.rfind(':');
  if (colon == std::string::npos) {
    std::cerr << "kickoffd: --listen takes HOST:PORT, not '" << listen << "'\n";
    return 2;
  }
  const std::string host = listen.substr(0, colon);
  int port = 0;
  try {
    port = std::stoi(listen.substr(colon + 1));
  } catch (...) {
    port = -1;
  }
  if (port < 0 || port > 65535) {
    std::cerr << "kickoffd: bad port in --listen " << listen << "\n";
    return 2;
  }
  if (!IsLoopback(host) && token_file.empty()) {
    std::cerr << "kickoffd: refusing to listen on " << host
              << " without --token-file: anyone on the network could drive it\n";
    return 2;
  }
  std::error_code ec;
  std::filesystem::create_directories(data_dir, ec);
  auto lock = kickoff::orchestrator::DataDirLock::Acquire(data_dir);
  if (!lock.ok()) {
    std::cerr << "kickoffd: " << lock.status().message() << "\n";
    return lock.status().code() == kickoff::StatusCode::kFailedPrecondition ? 2 : 1;
  }
  auto token = token_file.empty() ? kickoff::orchestrator::ReadOrCreateToken(data_dir + "/token")
                                  : kickoff::orchestrator::ReadServerToken(token_file);
  if (!token.ok()) {
    std::cerr << "kickoffd: " << token.status().message() << "\n";
    return token.status().code() == kickoff::StatusCode::kInvalidArgument ? 2 : 1;
  }
  kickoff::orchestrator::CoordinatorOptions copts;
  copts.lease_ms = lease_seconds * 1000;
  copts.max_batch_matches = max_batch_matches;
  auto coordinator = kickoff::orchestrator::Coordinator::Open(data_dir, copts);
  if (!coordinator.ok()) {
    std::cerr << "kickoffd: " << coordinator.status().message() << "\n";
    return 1;
  }
  // A file that would pass RLIMIT_FSIZE makes its write fail with EFBIG (an
  // upload refused with 507) instead of killing the daemon; a client that
  // hangs up is an error on its socket, not a SIGPIPE.
  std::signal(SIGXFSZ, SIG_IGN);
  std::signal(SIGPIPE, SIG_IGN);
  boost::asio::io_context io;
  kickoff::orchestrator::HttpServer server(io, **coordinator, *token, kickoff::NowMs);
  if (auto s = server.Listen(host, static_cast<uint16_t>(port)); !s.ok()) {
    std::cerr << "kickoffd: " << s.message() << "\n";
    return 1;
  }
  const std::string addr = host + ":" + std::to_string(server.port());
  {
    std::ofstream a(data_dir + "/kickoffd.addr.tmp");
    a << addr << "\n";
  }
  std::filesystem::rename(data_dir + "/kickoffd.addr.tmp", data_dir + "/kickoffd.addr", ec);
  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code&, int sig) {
    spdlog::info("kickoffd: signal {}, stopping", sig);
    server.Stop();
    io.stop();
  });
  server.Start();
  std::cout << "kickoffd listening on " << addr << std::endl;
  spdlog::info("kickoffd: data {}, lease {} s", data_dir, lease_seconds);
  io.run();
  std::filesystem::remove(data_dir + "/kickoffd.addr", ec);
  return 0;
}
