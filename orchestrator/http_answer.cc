#include "orchestrator/http_answer.h"

#include "core/utf8.h"

namespace kickoff::orchestrator {

namespace http = boost::beast::http;

StringResponse JsonResponse(int status, const nlohmann::json& body, unsigned version,
                            bool keep_alive) {
  StringResponse res{static_cast<http::status>(status), version};
  res.set(http::field::content_type, "application/json");
  res.set(http::field::server, "kickoffd");
  res.set(kNoSniffHeader, "nosniff");
  res.keep_alive(keep_alive);
  res.body() = DumpJson(body);  // a detail may quote bytes of the request that are not UTF-8
  res.prepare_payload();
  return res;
}

StringResponse ToHttp(const ApiResponse& r, unsigned version, bool keep_alive) {
  if (!r.text) {
    return JsonResponse(r.status, r.body, version, keep_alive);
  }
  StringResponse res{static_cast<http::status>(r.status), version};
  res.set(http::field::content_type, r.content_type);
  res.set(kNoSniffHeader, "nosniff");
  res.keep_alive(keep_alive);
  res.body() = *r.text;
  res.prepare_payload();
  return res;
}

StringResponse ErrorResponse(int status, const std::string& detail, unsigned version,
                             bool keep_alive) {
  return ToHttp(ApiResponse::Error(status, detail), version, keep_alive);
}

StringResponse FromStatus(const Status& s, unsigned version, bool keep_alive) {
  return ErrorResponse(HttpStatusFor(s.code()), s.message(), version, keep_alive);
}

StringResponse FromUi(UiResponse r, unsigned version, bool keep_alive) {
  StringResponse res{static_cast<http::status>(r.status), version};
  res.set(http::field::server, "kickoffd");
  res.set(http::field::content_type, r.content_type);
  for (const auto& [name, value] : r.headers) {
    res.insert(name, value);
  }
  res.keep_alive(keep_alive);
  res.body() = std::move(r.body);
  res.prepare_payload();
  return res;
}

}  // namespace kickoff::orchestrator
