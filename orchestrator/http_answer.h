// What kickoffd's answers are on the wire: an ApiResponse, a dashboard's
// UiResponse or a Status made a Beast response with the headers every
// answer carries (Server; X-Content-Type-Options: nosniff on the API's, the
// dashboard's own on its pages), and the writing of one, whole or (for a
// HEAD) its header alone. Pure but for WriteResponse; HttpServer's helpers.
#ifndef KICKOFF_ORCHESTRATOR_HTTP_ANSWER_H_
#define KICKOFF_ORCHESTRATOR_HTTP_ANSWER_H_

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "core/status.h"
#include "orchestrator/api_routes.h"
#include "orchestrator/ui_routes.h"

namespace kickoff::orchestrator {

using StringResponse = boost::beast::http::response<boost::beast::http::string_body>;

// Browsers take an answer as the type it says, never as what its bytes look
// like (a stored log served as a page): every API and download answer says so.
inline constexpr std::string_view kNoSniffHeader = "X-Content-Type-Options";

StringResponse JsonResponse(int status, const nlohmann::json& body, unsigned version,
                            bool keep_alive);
StringResponse ToHttp(const ApiResponse& r, unsigned version, bool keep_alive);
// {"error": CODE, "detail": detail}
StringResponse ErrorResponse(int status, const std::string& detail, unsigned version,
                             bool keep_alive);
StringResponse FromStatus(const Status& s, unsigned version, bool keep_alive);
StringResponse FromUi(UiResponse r, unsigned version, bool keep_alive);

// Writes res, or with `head` only its header: the answer to a HEAD is the
// GET's status and headers, its Content-Length included, without the body.
template <class Body>
boost::asio::awaitable<boost::beast::error_code> WriteResponse(
    boost::beast::tcp_stream& stream, boost::beast::http::response<Body>& res, bool head) {
  namespace http = boost::beast::http;
  auto tuple = boost::asio::as_tuple(boost::asio::use_awaitable);
  if (head) {
    http::response_serializer<Body> sr{res};
    auto [ec, n] = co_await http::async_write_header(stream, sr, tuple);
    co_return ec;
  }
  auto [ec, n] = co_await http::async_write(stream, res, tuple);
  co_return ec;
}

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_HTTP_ANSWER_H_
