#include "orchestrator/daemon.h"

#include <boost/asio/post.hpp>
#include <filesystem>
#include <fstream>

#include "core/clock.h"
#include "orchestrator/token.h"

namespace kickoff::orchestrator {

namespace fs = std::filesystem;

Result<std::unique_ptr<Daemon>> Daemon::Start(const DaemonOptions& options) {
  std::unique_ptr<Daemon> d(new Daemon());
  d->dir_ = DataDir(options.data_dir);
  std::error_code ec;
  fs::create_directories(options.data_dir, ec);
  KICKOFF_ASSIGN_OR_RETURN(d->lock_, DataDirLock::Acquire(options.data_dir));
  KICKOFF_ASSIGN_OR_RETURN(d->token_, options.token_file.empty()
                                          ? ReadOrCreateToken(d->dir_.Token())
                                          : ReadServerToken(options.token_file));
  KICKOFF_ASSIGN_OR_RETURN(d->coordinator_,
                           Coordinator::Open(options.data_dir, options.coordinator));
  UiAccessOptions ui;
  ui.secure_cookie = options.behind_tls;
  d->server_ =
      std::make_unique<HttpServer>(d->io_, *d->coordinator_, d->token_, NowMs, HttpLimits{}, ui);
  d->server_->SetReporter(options.reporter);
  // The dashboard's long reads on threads of their own, each on a read-only
  // coordinator of the same database.
  d->server_->SetReader([dir = options.data_dir] { return Coordinator::OpenReadOnly(dir); });
  KICKOFF_RETURN_IF_ERROR(d->server_->Listen(options.host, options.port));
  d->address_ = options.host + ":" + std::to_string(d->server_->port());
  const std::string tmp = d->dir_.Address() + ".tmp";
  {
    std::ofstream a(tmp);
    a << d->address_ << "\n";
    if (!a.flush()) {
      return Status::IoError(tmp + ": cannot write the address");
    }
  }
  fs::rename(tmp, d->dir_.Address(), ec);
  if (ec) {
    return Status::IoError(d->dir_.Address() + ": " + ec.message());
  }
  d->server_->Start();
  Daemon* self = d.get();
  d->coordinator_->StartVerifier(
      [self](std::function<void()> f) { boost::asio::post(self->io_, std::move(f)); });
  return d;
}

Daemon::~Daemon() {
  if (coordinator_) {
    coordinator_->StopVerifier();  // it posts to io_, which goes first
  }
  Stop();
  if (thread_.joinable()) {
    thread_.join();
  }
  std::error_code ec;
  if (!address_.empty()) {
    fs::remove(dir_.Address(), ec);
  }
}

void Daemon::Run() { io_.run(); }

void Daemon::RunInBackground() {
  thread_ = std::thread([this] { io_.run(); });
}

void Daemon::Stop() {
  boost::asio::post(io_, [this] {
    server_->Stop();
    io_.stop();
  });
}

}  // namespace kickoff::orchestrator
