#include "cli/local_data.h"

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <chrono>
#include <thread>

#include "core/secret.h"
#include "orchestrator/coordinator.h"
#include "orchestrator/http_server.h"

namespace kickoff::cli {

struct LocalData::Impl {
  std::unique_ptr<orchestrator::Coordinator> coordinator;
  boost::asio::io_context io;
  std::unique_ptr<orchestrator::HttpServer> server;
  std::unique_ptr<boost::asio::executor_work_guard<boost::asio::io_context::executor_type>> guard;
  std::thread thread;
};

Result<std::unique_ptr<LocalData>> LocalData::Open(const std::string& dir) {
  std::unique_ptr<LocalData> d(new LocalData);
  d->impl_ = std::make_unique<Impl>();
  Impl& im = *d->impl_;
  KICKOFF_ASSIGN_OR_RETURN(im.coordinator, orchestrator::Coordinator::OpenReadOnly(dir));
  const std::string token = RandomHex(16);
  auto now = [] {
    return std::chrono::duration_cast<std::chrono::milliseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
  im.server = std::make_unique<orchestrator::HttpServer>(im.io, *im.coordinator, token, now);
  KICKOFF_RETURN_IF_ERROR(im.server->Listen("127.0.0.1", 0));
  im.server->Start();
  im.guard =
      std::make_unique<boost::asio::executor_work_guard<boost::asio::io_context::executor_type>>(
          im.io.get_executor());
  im.thread = std::thread([&im] { im.io.run(); });
  d->endpoint_.host = "127.0.0.1";
  d->endpoint_.port = im.server->port();
  d->endpoint_.token = token;
  return d;
}

LocalData::~LocalData() {
  if (impl_ == nullptr || !impl_->thread.joinable()) {
    return;
  }
  impl_->server->Stop();
  impl_->guard.reset();
  impl_->io.stop();
  impl_->thread.join();
}

}  // namespace kickoff::cli
