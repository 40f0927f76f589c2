// Endpoint::Parse and UrlEncode: the coordinator's address as the CLI and
// the worker are given it, and the escaping of what goes into a target.
#include "client/api_client.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace kickoff::client {
namespace {

using ::testing::HasSubstr;

TEST(EndpointTest, AddressesItCanHonourAreRead) {
  struct Case {
    std::string url, host;
    uint16_t port;
    std::string shown;
  };
  const std::vector<Case> cases = {
      {"127.0.0.1:7700", "127.0.0.1", 7700, "http://127.0.0.1:7700"},
      {"http://127.0.0.1:8080", "127.0.0.1", 8080, "http://127.0.0.1:8080"},
      {"http://localhost:8080/", "localhost", 8080, "http://localhost:8080"},
      {"HTTP://kickoff.example:1", "kickoff.example", 1, "http://kickoff.example:1"},
      {"localhost", "localhost", 7700, "http://localhost:7700"},
      {"http://node-3", "node-3", 7700, "http://node-3:7700"},
      {"http://[::1]:9000", "::1", 9000, "http://[::1]:9000"},
      {"[::1]:65535", "::1", 65535, "http://[::1]:65535"},
  };
  for (const Case& c : cases) {
    Result<Endpoint> e = Endpoint::Parse(c.url);
    ASSERT_TRUE(e.ok()) << c.url << ": " << e.status().ToString();
    EXPECT_EQ(e->host, c.host) << c.url;
    EXPECT_EQ(e->port, c.port) << c.url;
    EXPECT_EQ(e->ToString(), c.shown) << c.url;
  }
}

// The old parser took "http://host:8080/x" for port 8080 and dropped the
// path (std::stoi("8080/x")), so a client pointed at a base path talked to
// the root without a word.
TEST(EndpointTest, WhatItCannotHonourIsRefusedSayingWhat) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"http://host:8080/x", "a path is not supported"},
      {"http://host:8080/v1/", "a path is not supported"},
      {"host:8080/x", "a path is not supported"},
      {"http://host:8080//", "a path is not supported"},
      {"https://host:8443", "only http:// coordinators are supported"},
      {"ftp://host:21", "only http:// coordinators are supported"},
      {"http://user:secret@host:8080", "a user or password in the URL is not supported"},
      {"http://host:8080?x=1", "a query or fragment is not supported"},
      {"http://host:8080/#top", "a query or fragment is not supported"},
      {"http://host:0", "bad port '0' (1 to 65535)"},
      {"http://host:65536", "bad port '65536' (1 to 65535)"},
      {"http://host:99999999999999999999", "bad port '99999999999999999999'"},
      {"http://host:", "bad port '' (1 to 65535)"},
      {"http://host:80x", "bad port '80x' (1 to 65535)"},
      {"http://host:x", "bad port 'x' (1 to 65535)"},
      {"http://:8080", "no host"},
      {"", "no host"},
      {"http://ho%41st:1", "a percent escape in the host name is not supported"},
      {"http://ho st:1", "not a URL"},
  };
  for (const auto& [url, why] : cases) {
    Result<Endpoint> e = Endpoint::Parse(url);
    ASSERT_FALSE(e.ok()) << url << " read as " << e->ToString();
    EXPECT_EQ(e.status().code(), StatusCode::kInvalidArgument) << url;
    EXPECT_THAT(e.status().message(), HasSubstr("coordinator URL '" + url + "': " + why));
  }
}

TEST(UrlEncodeTest, EverythingButUnreservedCharactersIsEscaped) {
  EXPECT_EQ(UrlEncode("Az09-._~"), "Az09-._~");
  EXPECT_EQ(UrlEncode("a+b c/d%e?f&g=h#"), "a%2Bb%20c%2Fd%25e%3Ff%26g%3Dh%23");
  EXPECT_EQ(UrlEncode(std::string("\0\xff", 2)), "%00%FF");
}

}  // namespace
}  // namespace kickoff::client
