// Query parameters and the Host and Origin checks of `mib serve`.
#include "mib/server/request_checks.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "mib/offline/error.h"

namespace mib {
namespace {

using Query = std::vector<std::pair<std::string, std::string>>;

std::string error_of(const std::function<void()>& body) {
  try {
    body();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(QueryParams, TakesOnlyTheNamesARouteAllowsOnce) {
  EXPECT_EQ(error_of([] {
              QueryParams(Query{{"clip", "a.bvh"}, {"mirorr", "1"}}, {"clip", "mirror"});
            }),
            "unknown query parameter \"mirorr\" (expected clip, mirror)");
  EXPECT_EQ(error_of([] {
              QueryParams(Query{{"x", "1"}}, {});
            }),
            "unknown query parameter \"x\" (this route takes none)");
  EXPECT_EQ(error_of([] {
              QueryParams(Query{{"clip", "a"}, {"clip", "b"}}, {"clip"});
            }),
            "query parameter \"clip\" is given more than once");
  const QueryParams query(Query{{"clip", "a.bvh"}}, {"clip", "mirror"});
  EXPECT_EQ(query.required("clip"), "a.bvh");
  EXPECT_FALSE(query.optional("mirror"));
  EXPECT_EQ(error_of([&] { query.required("mirror"); }), "missing query parameter \"mirror\"");
}

TEST(QueryParams, ReadsBooleansAndFileNames) {
  for (const char* yes : {"true", "1"}) {
    EXPECT_TRUE(QueryParams(Query{{"mirror", yes}}, {"mirror"}).boolean("mirror", false));
  }
  for (const char* no : {"false", "0"}) {
    EXPECT_FALSE(QueryParams(Query{{"mirror", no}}, {"mirror"}).boolean("mirror", true));
  }
  EXPECT_TRUE(QueryParams(Query{}, {"mirror"}).boolean("mirror", true));
  EXPECT_EQ(error_of([] {
              QueryParams(Query{{"mirror", "yes"}}, {"mirror"}).boolean("mirror", false);
            }),
            "query parameter \"mirror\": expected true or false, got \"yes\"");

  EXPECT_EQ(QueryParams(Query{{"name", "my keys.json"}}, {"name"}).file_name("name", "x"),
            "my keys.json");
  EXPECT_EQ(QueryParams(Query{}, {"name"}).file_name("name", "keys.json"), "keys.json");
  for (const char* bad : {"", "a/b.json", "..", ".", "a\\b", "a\nb"}) {
    EXPECT_NE(error_of([&] {
                QueryParams(Query{{"name", bad}}, {"name"}).file_name("name", "x");
              }),
              "")
        << bad;
  }
  EXPECT_NE(error_of([] {
              QueryParams(Query{{"name", std::string(101, 'a')}}, {"name"}).file_name("name", "x");
            }),
            "");
}

TEST(HostChecks, KnowLoopbackNames) {
  for (const char* host : {"localhost", "LocalHost", "127.0.0.1", "127.1.2.3", "::1"}) {
    EXPECT_TRUE(is_loopback_host(host)) << host;
  }
  for (const char* host :
       {"0.0.0.0", "192.168.1.2", "example.com", "::", "127.0.0.1.evil.com", ""}) {
    EXPECT_FALSE(is_loopback_host(host)) << host;
  }
  for (const char* header : {"127.0.0.1:8080", "localhost", "localhost:1", "[::1]:8080", "[::1]"}) {
    EXPECT_TRUE(host_header_is_loopback(header)) << header;
  }
  for (const char* header :
       {"evil.example:8080", "", "[::1", "::1", "[::1]x", "127.0.0.1.nip.io"}) {
    EXPECT_FALSE(host_header_is_loopback(header)) << header;
  }
}

TEST(HostChecks, OriginMustBeTheServersOwn) {
  EXPECT_TRUE(origin_matches_host("http://127.0.0.1:8080", "127.0.0.1:8080"));
  EXPECT_TRUE(origin_matches_host("http://LOCALHOST:8080", "localhost:8080"));
  EXPECT_FALSE(origin_matches_host("http://evil.example", "127.0.0.1:8080"));
  EXPECT_FALSE(origin_matches_host("http://127.0.0.1:9999", "127.0.0.1:8080"));
  EXPECT_FALSE(origin_matches_host("null", "127.0.0.1:8080"));
}

}  // namespace
}  // namespace mib
