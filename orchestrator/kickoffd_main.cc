// kickoffd: the coordinator daemon. Thin: flags, the Daemon (daemon.h: the
// data directory's lock, the token, the coordinator, the HTTP server),
// signals. Exit 0 after SIGTERM/SIGINT, 2 on bad flags, a
// token file it refuses or a data directory another coordinator holds, 1
// when it cannot start.
#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <boost/asio.hpp>
#include <chrono>
#include <csignal>
#include <iostream>
#include <optional>

#include "core/batch_spec.h"
#include "orchestrator/api_routes.h"
#include "orchestrator/daemon.h"
#include "orchestrator/report_source.h"

namespace {

bool IsLoopback(const std::string& host) {
  boost::system::error_code ec;
  auto a = boost::asio::ip::make_address(host, ec);
  return !ec && a.is_loopback();
}

// HOST:PORT into the daemon's options; why not when it does not read.
kickoff::Status ReadListen(const std::string& listen, kickoff::orchestrator::DaemonOptions& o) {
  const auto colon = listen.rfind(':');
  if (colon == std::string::npos) {
    return kickoff::Status::InvalidArgument("--listen takes HOST:PORT, not '" + listen + "'");
  }
  o.host = listen.substr(0, colon);
  const std::optional<int64_t> port = kickoff::orchestrator::ToInt(listen.substr(colon + 1));
  if (!port || *port < 0 || *port > 65535) {
    return kickoff::Status::InvalidArgument("bad port in --listen " + listen);
  }
  o.port = static_cast<uint16_t>(*port);
  if (!IsLoopback(o.host) && o.token_file.empty()) {
    return kickoff::Status::InvalidArgument(
        "refusing to listen on " + o.host +
        " without --token-file: anyone on the network could drive it");
  }
  return kickoff::Status::Ok();
}

// Every thread of every worker holds a connection of its own: a thousand
// nodes are many thousands of sockets, past the soft limit of 1,024
// descriptors that most systems start a process with.
void RaiseOpenFileLimit() {
  rlimit r{};
  if (getrlimit(RLIMIT_NOFILE, &r) == 0 && r.rlim_cur < r.rlim_max) {
    r.rlim_cur = r.rlim_max;
    if (setrlimit(RLIMIT_NOFILE, &r) != 0) {
      spdlog::warn("kickoffd: cannot raise the open file limit to {}", r.rlim_max);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"kickoffd: the kickoff coordinator"};
  kickoff::orchestrator::DaemonOptions options;
  std::string listen = "127.0.0.1:7700";
  int64_t lease_seconds = 60;
  int64_t& max_batch_matches = options.coordinator.max_batch_matches;
  app.add_option("--data", options.data_dir, "Data directory (kickoff.db, artifacts/)")->required();
  app.add_option("--listen", listen, "HOST:PORT to listen on (port 0 picks one)");
  app.add_option("--token-file", options.token_file,
                 "File holding the bearer token (default: DATA/token, created)");
  app.add_option("--lease-seconds", lease_seconds, "Lease length; heartbeats renew it")
      ->check(CLI::Range(2, 86400));
  app.add_option("--max-batch-matches", max_batch_matches,
                 "Largest batch taken in one submission (it is stored while other requests wait)")
      ->check(CLI::Range(int64_t{1}, kickoff::kMaxBatchMatches));
  app.add_option("--artifact-root", options.coordinator.artifact_root,
                 "Directory shared with the workers (the cluster's shared filesystem): workers "
                 "started with the same --artifact-root write their logs there instead of "
                 "uploading them");
  app.add_flag("--behind-tls", options.behind_tls,
               "Browsers reach kickoffd through a TLS proxy: the dashboard's session cookie is "
               "Secure (sent over https only)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  options.coordinator.lease_ms = lease_seconds * 1000;
  options.reporter = kickoff::orchestrator::ReportBatch;
  if (kickoff::Status s = ReadListen(listen, options); !s.ok()) {
    std::cerr << "kickoffd: " << s.message() << "\n";
    return 2;
  }
  // A file that would pass RLIMIT_FSIZE makes its write fail with EFBIG (an
  // upload refused with 507) instead of killing the daemon; a client that
  // hangs up is an error on its socket, not a SIGPIPE.
  std::signal(SIGXFSZ, SIG_IGN);
  std::signal(SIGPIPE, SIG_IGN);
  RaiseOpenFileLimit();
  auto daemon = kickoff::orchestrator::Daemon::Start(options);
  if (!daemon.ok()) {
    std::cerr << "kickoffd: " << daemon.status().message() << "\n";
    // Another coordinator's directory, or a token file refused: the user's to fix.
    const kickoff::StatusCode code = daemon.status().code();
    return code == kickoff::StatusCode::kFailedPrecondition ||
                   code == kickoff::StatusCode::kInvalidArgument
               ? 2
               : 1;
  }
  boost::asio::signal_set signals((*daemon)->io(), SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code&, int sig) {
    spdlog::info("kickoffd: signal {}, stopping", sig);
    (*daemon)->Stop();
  });
  std::cout << "kickoffd listening on " << (*daemon)->address() << std::endl;
  spdlog::info("kickoffd: data {}, lease {} s{}{}", options.data_dir, lease_seconds,
               options.coordinator.artifact_root.empty()
                   ? ""
                   : ", shared artifact root " + options.coordinator.artifact_root,
               options.behind_tls ? ", behind TLS (Secure session cookie)" : "");
  (*daemon)->Run();
  return 0;
}
