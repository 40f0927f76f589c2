// The route table on a real coordinator, without sockets.
#include "orchestrator/api_routes.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/strict_json.h"
#include "tests/support/temp_dir.h"

namespace kickoff::orchestrator {
namespace {

using kickoff::testing::SourcePath;
using nlohmann::json;
using ::testing::HasSubstr;

class ApiRouterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto c = Coordinator::Open(dir_.File("data"), {});
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    c_ = std::move(c).value();
    router_ = std::make_unique<ApiRouter>(*c_);
  }
  ApiResponse Call(std::string_view method, std::string_view target, const json& body = json()) {
    return router_->Handle(method, target, body.is_null() ? "" : body.dump(), 1000);
  }
  json Submission() {
    json spec = *ReadStrictJsonFile(SourcePath("configs/matchups/demo.json"));
    spec["matchups"] = json::array({spec["matchups"][0]});
    spec["matchups"][0]["rounds"] = 1;
    spec.erase("report");
    return {{"spec", spec},
            {"teams", *ReadStrictJsonFile(SourcePath("configs/teams/minisim.json"))},
            {"server", *ReadStrictJsonFile(SourcePath("configs/servers/minisim.json"))}};
  }

  // A match task leased by worker "w", as the lease route answers it; null
  // (and a failure) when none is.
  json LeaseOne() {
    ApiResponse lease =
        Call("POST", "/v1/lease", {{"worker", "w"}, {"kinds", {"match"}}, {"slots", 1}});
    EXPECT_EQ(lease.status, 200) << lease.body.dump();
    EXPECT_EQ(lease.body["tasks"].size(), 1u) << lease.body.dump();
    return lease.status == 200 && lease.body["tasks"].size() == 1 ? lease.body["tasks"][0] : json();
  }

  kickoff::testing::TempDir dir_;
  std::unique_ptr<Coordinator> c_;
  std::unique_ptr<ApiRouter> router_;
};

TEST_F(ApiRouterTest, ABatchGoesInAndIsListedShownCancelledAndRetried) {
  ApiResponse submitted = Call("POST", "/v1/batches", Submission());
  ASSERT_EQ(submitted.status, 201) << submitted.body.dump();
  const std::string id = std::to_string(submitted.body["id"].get<int64_t>());
  ApiResponse list = Call("GET", "/v1/batches?last=5");
  EXPECT_EQ(list.status, 200);
  EXPECT_EQ(list.body["batches"].size(), 1u);
  EXPECT_EQ(Call("GET", "/v1/batches/" + id).body["id"].get<int64_t>(), std::stoll(id));
  EXPECT_EQ(Call("GET", "/v1/batches/" + id + "/results").status, 200);
  ApiResponse retried = Call("POST", "/v1/batches/" + id + "/retry", json::object());
  EXPECT_EQ(retried.status, 200);
  EXPECT_EQ(retried.body["requeued_tasks"], 0);
  EXPECT_EQ(Call("POST", "/v1/batches/" + id + "/cancel", json::object()).status, 200);
  EXPECT_EQ(Call("POST", "/v1/batches/" + id + "/retry", json::object()).status, 409);
}

TEST_F(ApiRouterTest, AWorkerLeasesBeatsAndCompletesThroughTheTable) {
  ASSERT_EQ(Call("POST", "/v1/batches", Submission()).status, 201);
  const json task = LeaseOne();
  ASSERT_FALSE(task.is_null());
  const std::string tid = std::to_string(task["id"].get<int64_t>());
  const json attempt = {{"attempt_id", task["attempt_id"]}};
  ApiResponse beat = Call("POST", "/v1/tasks/" + tid + "/heartbeat", attempt);
  EXPECT_EQ(beat.status, 200);
  EXPECT_EQ(beat.body["lease_ms"], 60'000);
  ApiResponse up = Call("GET", "/v1/tasks/" + tid + "/uploads/game.rcg.gz?attempt_id=" +
                                   task["attempt_id"].get<std::string>());
  EXPECT_EQ(up.status, 200);
  EXPECT_EQ(up.body["complete"], false);
  ApiResponse done = Call("POST", "/v1/tasks/" + tid + "/complete",
                          {{"attempt_id", task["attempt_id"]}, {"success", false}, {"error", "x"}});
  EXPECT_EQ(done.status, 200) << done.body.dump();
  EXPECT_EQ(Call("POST", "/v1/tasks/" + tid + "/heartbeat", attempt).status, 409);
}

// The dashboard's reads: one match's row whole, the results without what a
// large table need not carry, and the reports of whoever builds them.
TEST_F(ApiRouterTest, OneMatchBriefResultsAndTheReportOfAReporter) {
  ASSERT_EQ(Call("POST", "/v1/batches", Submission()).status, 201);
  const json task = LeaseOne();
  ASSERT_FALSE(task.is_null());
  const std::string tid = std::to_string(task["id"].get<int64_t>());
  ApiResponse done = Call("POST", "/v1/tasks/" + tid + "/complete",
                          {{"attempt_id", task["attempt_id"]},
                           {"success", true},
                           {"result",
                            {{"outcome", "completed"},
                             {"left_score", 2},
                             {"right_score", 1},
                             {"provenance", {{"worker", "w"}, {"server_version", "minisim 1"}}},
                             {"timings", {{"kick_off_ms", 5}}}}}});
  ASSERT_EQ(done.status, 200) << done.body.dump();
  ApiResponse one = Call("GET", "/v1/tasks/" + tid + "/match");
  ASSERT_EQ(one.status, 200) << one.body.dump();
  EXPECT_EQ(one.body["batch"], 1);
  ASSERT_EQ(one.body["matches"].size(), 1u);
  EXPECT_EQ(one.body["matches"][0]["left_score"], 2);
  EXPECT_EQ(one.body["matches"][0]["provenance"]["server_version"], "minisim 1");
  const json full = Call("GET", "/v1/batches/1/results").body["matches"][0];
  EXPECT_EQ(one.body["matches"][0], full);
  const json brief = Call("GET", "/v1/batches/1/results?brief=1").body["matches"][0];
  EXPECT_EQ(brief["left_score"], 2);
  EXPECT_EQ(brief["worker"], "w");
  EXPECT_EQ(brief["provenance"], json::object());
  EXPECT_EQ(brief["timings"], json::object());
  EXPECT_EQ(Call("GET", "/v1/tasks/999/match").status, 404);

  EXPECT_EQ(Call("GET", "/v1/batches/1/report").status, 404);  // no reporter
  router_->SetReporter([](Coordinator&, int64_t batch, int64_t now_ms) -> Result<json> {
    return json{{"batch", batch}, {"now", now_ms}};
  });
  EXPECT_EQ(Call("GET", "/v1/batches/1/report").body, (json{{"batch", 1}, {"now", 1000}}));
}

TEST_F(ApiRouterTest, QueriesAreReadAndBadOnesSaySo) {
  EXPECT_EQ(Call("GET", "/v1/datasets?team=Helios2017&shards=1").status, 200);
  ApiResponse bad = Call("GET", "/v1/datasets?batch=x");
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(bad.body["detail"], "batch: not a batch id: x");
  EXPECT_EQ(Call("GET", "/v1/models?batch=1,2&curves=1").status, 200);
  EXPECT_EQ(Call("GET", "/v1/models?batch=1,,2").body["detail"],
            "batch: not a list of batch ids: 1,,2");
}

TEST_F(ApiRouterTest, UnknownRoutesIdsAndBodiesAreRefusedWithWhy) {
  ApiResponse none = Call("GET", "/v1/nothing/here?x=1");
  EXPECT_EQ(none.status, 404);
  EXPECT_EQ(none.body["error"], "not_found");
  EXPECT_EQ(none.body["detail"], "no route GET /v1/nothing/here?x=1");
  EXPECT_EQ(Call("DELETE", "/v1/batches").body["detail"], "no route DELETE /v1/batches");
  EXPECT_EQ(Call("GET", "/v1/batches/abc").body["detail"], "no batch abc");
  EXPECT_EQ(Call("POST", "/v1/tasks/x/heartbeat", json::object()).body["detail"], "no task x");
  EXPECT_EQ(Call("GET", "/v1/batches/7").status, 404);
  ApiResponse body_on_get = router_->Handle("GET", "/v1/batches", "{}", 1000);
  EXPECT_EQ(body_on_get.status, 400);
  EXPECT_EQ(body_on_get.body["detail"], "GET requests take no body");
  ApiResponse not_json = router_->Handle("POST", "/v1/batches", "{\"spec\": ", 1000);
  EXPECT_EQ(not_json.status, 400);
  EXPECT_THAT(not_json.body["detail"].get<std::string>(), HasSubstr("body"));
}

// In a path '+' is a plus (RFC 3986); only a form's query makes it a space.
// The hand-written decoder made "/v1/batches/1+2" batch "1 2", and let a
// broken escape through as it was.
TEST_F(ApiRouterTest, APlusInAPathIsAPlusAndABrokenEscapeIsA400) {
  EXPECT_EQ(Call("GET", "/v1/batches/1+2").body["detail"], "no batch 1+2");
  ApiResponse broken = Call("GET", "/v1/batches/%zz");
  EXPECT_EQ(broken.status, 400);
  EXPECT_EQ(broken.body["detail"],
            "request target \"/v1/batches/%zz\": a '%' not followed by two hex digits at byte 12");
  ApiResponse twice = Call("GET", "/v1/batches?last=1&last=2");
  EXPECT_EQ(twice.status, 400);
  EXPECT_THAT(twice.body["detail"].get<std::string>(), HasSubstr("\"last\" given twice"));
}

TEST(ParseTargetTest, SegmentsAndQueryAreDecodedPlusesAsTheyMean) {
  Result<Target> t = ParseTarget("/v1//tasks/7/artifacts/a+b%20c%2Bd%2Fe/?x=c+d&y=e%2Bf&&z");
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_EQ(t->segments, (std::vector<std::string>{"v1", "tasks", "7", "artifacts", "a+b c+d/e"}));
  EXPECT_EQ(t->Get("x"), "c d");
  EXPECT_EQ(t->Get("y"), "e+f");
  EXPECT_EQ(t->Get("z"), "");
  EXPECT_EQ(t->query.size(), 3u);
  EXPECT_TRUE(ParseTarget("/")->segments.empty());
}

TEST(ParseTargetTest, TargetsThatCannotBeReadAreRefusedSayingWhy) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"/v1/%zz", "a '%' not followed by two hex digits at byte 4"},
      {"/v1/a%4", "a '%' not followed by two hex digits at byte 5"},
      {"/v1?x=%g0", "a '%' not followed by two hex digits at byte 6"},
      {"/v1/a%00b", "an encoded NUL in a path segment"},
      {"/v1?x=a%00", "an encoded NUL in the query"},
      {"/v1?a=1&a=2", "query parameter \"a\" given twice"},
      {"http://host/v1", "not a path with an optional query"},
      {"*", "not a path with an optional query"},
      {"v1/batches", "not a path with an optional query"},
      {"/v1 x", "not a path with an optional query"},
      {"/v1#x", "not a path with an optional query"},
      {"", "not a path with an optional query"},
  };
  for (const auto& [target, why] : cases) {
    Result<Target> t = ParseTarget(target);
    ASSERT_FALSE(t.ok()) << target;
    EXPECT_EQ(t.status().code(), StatusCode::kInvalidArgument) << target;
    EXPECT_THAT(t.status().message(), HasSubstr("request target \"" + target + "\": " + why));
  }
  // Shown safely: a control byte of the target is escaped in the message.
  EXPECT_THAT(ParseTarget("/v1/\x1b[2J").status().message(), HasSubstr("\\x1b"));
}

TEST_F(ApiRouterTest, HealthAndMetrics) {
  EXPECT_EQ(Call("GET", "/v1/health").body, json({{"ok", true}}));
  ApiResponse m = Call("GET", "/metrics");
  EXPECT_EQ(m.status, 200);
  ASSERT_TRUE(m.text.has_value());
  EXPECT_EQ(m.content_type, "text/plain; version=0.0.4");
  EXPECT_THAT(*m.text, HasSubstr("kickoff_tasks{kind=\"match\",state=\"queued\"}"));
}

TEST_F(ApiRouterTest, TheTableSaysBeforeAnyBodyWhetherARouteExistsAndTakesOne) {
  EXPECT_EQ(router_->TakesBody("POST", *ParseTarget("/v1/lease")), true);
  EXPECT_EQ(router_->TakesBody("POST", *ParseTarget("/v1/batches/3/cancel")), true);
  EXPECT_EQ(router_->TakesBody("GET", *ParseTarget("/v1/batches/3?x=1")), false);
  EXPECT_EQ(router_->TakesBody("GET", *ParseTarget("/v1/lease")), std::nullopt);
  EXPECT_EQ(router_->TakesBody("POST", *ParseTarget("/v1/batches/x/cancel")), std::nullopt);
  EXPECT_EQ(router_->TakesBody("DELETE", *ParseTarget("/v1/batches")), std::nullopt);
  const std::vector<std::string> routes = router_->Routes();
  EXPECT_THAT(routes, ::testing::Contains("GET /v1/batches/:batch/results"));
  EXPECT_THAT(routes, ::testing::Contains("POST /v1/heartbeat"));
  for (const std::string& route : routes) {
    const std::string method = route.substr(0, route.find(' '));
    std::string path = route.substr(route.find(' ') + 1);
    for (const char* from : {":batch", ":task", ":name"}) {
      if (size_t at = path.find(from); at != std::string::npos) {
        path.replace(at, std::string(from).size(), "1");
      }
    }
    EXPECT_TRUE(method == "GET" || method == "POST") << route;
    EXPECT_EQ(router_->TakesBody(method, *ParseTarget(path)), method == "POST") << route;
  }
}

}  // namespace
}  // namespace kickoff::orchestrator
