// `mib serve`'s HTTP side on a free port: the page and its files, JSON errors for what httplib
// answers itself (bodies over the limit, malformed requests, unknown pages), the Host and Origin
// checks, concurrent clients, and stopping.
#include "mib/server/http_server.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "mib/offline/error.h"
#include "shipped_model.h"

namespace mib {
namespace {

using nlohmann::json;

const std::string kSource = MIB_SOURCE_DIR;

using test::default_model;

const char* kTwoKeys = R"({"start": {"clip": "walk_normal.bvh", "frame": 45},
  "keys": [{"clip": "run_normal.bvh", "frame": 30, "time": 1.0}]})";

// The answer to a raw request (for requests no HTTP client would send): read up to the end of
// its body (the server keeps the connection open), or until 5 s pass.
std::string exchange(int port, const std::string& request) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  timeval timeout{5, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string answer;
  if (connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0 &&
      write(fd, request.data(), request.size()) == static_cast<ssize_t>(request.size())) {
    char buffer[4096];
    ssize_t n = 0;
    while ((n = read(fd, buffer, sizeof(buffer))) > 0) {
      answer.append(buffer, static_cast<size_t>(n));
      const size_t end = answer.find("\r\n\r\n");
      const size_t length = answer.find("Content-Length: ");
      if (end != std::string::npos && length != std::string::npos &&
          answer.size() >= end + 4 + std::stoul(answer.substr(length + 16))) {
        break;
      }
    }
  }
  close(fd);
  return answer;
}

class HttpServerTest : public testing::Test {
 protected:
  static ApiLimits limits() {
    ApiLimits l;
    l.max_body_bytes = 4096;
    return l;
  }
  HttpServerTest()
      : api_(default_model(), "bandai-namco.mib", ClipRoots({kSource + "/examples"}), limits()),
        server_(&api_, options()) {
    port_ = server_.bind();
    thread_ = std::thread([this] { server_.run(); });
  }
  ~HttpServerTest() override {
    server_.stop();
    thread_.join();
  }
  static ServeOptions options() {
    ServeOptions o;
    o.host = "127.0.0.1";
    o.port = 0;
    return o;
  }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(30);
    return c;
  }

  AuthoringApi api_;
  AuthoringServer server_;
  int port_ = 0;
  std::thread thread_;
};

TEST_F(HttpServerTest, ServesThePageAndItsFiles) {
  httplib::Client c = client();
  auto page = c.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(page->body.find("<title>mib authoring</title>"), std::string::npos);
  for (const char* file : {"/app.js", "/app.css", "/three.js", "/motion_view.js", "/stage.js"}) {
    auto response = c.Get(file);
    ASSERT_TRUE(response) << file;
    EXPECT_EQ(response->status, 200) << file;
    EXPECT_GT(response->body.size(), 100u) << file;
  }
  auto missing = c.Get("/etc/passwd");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  EXPECT_EQ(json::parse(missing->body)["error"], "no page /etc/passwd (the tool is at /)");
}

TEST_F(HttpServerTest, AnswersTheApiWithJsonErrors) {
  httplib::Client c = client();
  auto info = c.Get("/api/info");
  ASSERT_TRUE(info);
  EXPECT_EQ(info->status, 200);
  EXPECT_EQ(json::parse(info->body)["model"]["name"], "bandai-namco.mib");

  auto generated = c.Post("/api/generate", kTwoKeys, "application/json");
  ASSERT_TRUE(generated);
  EXPECT_EQ(generated->status, 200);
  EXPECT_EQ(json::parse(generated->body)["frames"], 41);

  auto traversal = c.Get("/api/clip?clip=..%2F..%2Fetc%2Fpasswd");
  ASSERT_TRUE(traversal);
  EXPECT_EQ(traversal->status, 400);
  EXPECT_NE(json::parse(traversal->body)["error"].get<std::string>().find("\"..\""),
            std::string::npos);

  auto exported = c.Post("/api/export?format=bvh&name=walk", kTwoKeys, "application/json");
  ASSERT_TRUE(exported);
  EXPECT_EQ(exported->status, 200);
  EXPECT_EQ(exported->get_header_value("Content-Disposition"), "attachment; filename=\"walk.bvh\"");
  EXPECT_EQ(exported->body.rfind("HIERARCHY", 0), 0u);

  auto huge = c.Post("/api/generate", std::string(100000, '{'), "application/json");
  ASSERT_TRUE(huge);
  EXPECT_EQ(huge->status, 413);
  EXPECT_EQ(json::parse(huge->body)["error"], "the request body is too large");

  auto method = c.Delete("/api/info");
  ASSERT_TRUE(method);
  EXPECT_EQ(method->status, 405);
}

TEST_F(HttpServerTest, SurvivesMalformedRequests) {
  const std::string garbage = exchange(port_, "GARBAGE\r\n\r\n");
  EXPECT_EQ(garbage.rfind("HTTP/1.1 400", 0), 0u) << garbage;
  EXPECT_NE(garbage.find("{\"error\":\"bad request\"}"), std::string::npos) << garbage;
  const std::string bad_length = exchange(
      port_, "POST /api/generate HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: abc\r\n\r\n");
  EXPECT_EQ(bad_length.rfind("HTTP/1.1 400", 0), 0u) << bad_length;
  const std::string bad_chunk = exchange(port_,
                                         "POST /api/generate HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                                         "Transfer-Encoding: chunked\r\n\r\nzz\r\n");
  EXPECT_EQ(bad_chunk.rfind("HTTP/1.1 400", 0), 0u) << bad_chunk;
  const std::string no_host = exchange(port_, "GET /api/info HTTP/1.1\r\n\r\n");
  EXPECT_EQ(no_host.rfind("HTTP/1.1 403", 0), 0u) << no_host;
  auto info = client().Get("/api/info");
  ASSERT_TRUE(info);
  EXPECT_EQ(info->status, 200);
}

TEST_F(HttpServerTest, RefusesOtherOrigins) {
  httplib::Client c = client();
  auto rebound = c.Get("/api/info", {{"Host", "evil.example:8080"}});
  ASSERT_TRUE(rebound);
  EXPECT_EQ(rebound->status, 403);
  EXPECT_NE(json::parse(rebound->body)["error"].get<std::string>().find("evil.example"),
            std::string::npos);
  auto cross =
      c.Post("/api/generate", {{"Origin", "http://evil.example"}}, kTwoKeys, "application/json");
  ASSERT_TRUE(cross);
  EXPECT_EQ(cross->status, 403);
  const std::string self = "http://127.0.0.1:" + std::to_string(port_);
  auto same = c.Post("/api/generate", {{"Origin", self}}, kTwoKeys, "application/json");
  ASSERT_TRUE(same);
  EXPECT_EQ(same->status, 200);
}

TEST_F(HttpServerTest, ServesConcurrentClients) {
  std::vector<std::thread> threads;
  std::vector<int> ok(4, 0);
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      httplib::Client c = client();
      for (int i = 0; i < 3; ++i) {
        auto generated = c.Post("/api/generate", kTwoKeys, "application/json");
        auto bad = c.Post("/api/generate", "{", "application/json");
        if (generated && generated->status == 200 && bad && bad->status == 400) ++ok[t];
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(ok, std::vector<int>(4, 3));
}

TEST(HttpServer, ReportsAnAddressThatCannotBeBound) {
  AuthoringApi api(default_model(), "m", ClipRoots({kSource + "/examples"}));
  ServeOptions options;
  options.host = "256.1.2.3";
  options.port = 0;
  AuthoringServer server(&api, options);
  EXPECT_THROW(server.bind(), Error);
  server.stop();  // before run: run() then returns at once
  server.run();
}

}  // namespace
}  // namespace mib
