#include "mib/server/http_server.h"

#include <fmt/core.h>
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "app_files.h"
#include "mib/offline/error.h"
#include "mib/server/request_checks.h"

namespace mib {
namespace {

// Enough for a page's few parallel requests and a second client; the in-betweening itself is
// serialised by the API anyway.
constexpr size_t kThreads = 8;

const char* status_text(int status) {
  switch (status) {
    case 400:
      return "bad request";
    case 403:
      return "forbidden";
    case 404:
      return "not found";
    case 405:
      return "method not allowed";
    case 408:
      return "the request took too long to arrive";
    case 413:
      return "the request body is too large";
    case 414:
      return "the request URI is too long";
    case 500:
      return "internal error";
    default:
      return "the request failed";
  }
}

void send(const ApiResponse& from, httplib::Response* to) {
  to->status = from.status;
  to->set_header("Cache-Control", "no-store");
  to->set_header("X-Content-Type-Options", "nosniff");
  if (!from.filename.empty()) {
    std::string name = from.filename;
    for (char& c : name) {
      if (c == '"' || c == '\\' || c == ';') c = '_';
    }
    to->set_header("Content-Disposition", fmt::format("attachment; filename=\"{}\"", name));
  }
  to->set_content(from.body, from.content_type.c_str());
}

// The query string's parameters only: httplib also puts the fields of a form-encoded body into
// `params`, and a keys file sent without a content type (curl --data) would land there.
ApiRequest api_request(const httplib::Request& request) {
  ApiRequest out;
  out.method = request.method;
  out.path = request.path;
  const size_t question = request.target.find('?');
  if (question != std::string::npos) {
    httplib::Params params;
    httplib::detail::parse_query_text(request.target.substr(question + 1), params);
    for (const auto& [name, value] : params) out.query.emplace_back(name, value);
  }
  out.body = request.body;
  return out;
}

}  // namespace

struct AuthoringServer::Impl {
  AuthoringApi* api = nullptr;
  ServeOptions options;
  httplib::Server server;
  int port = -1;
  std::mutex mutex;  // guards the two flags
  bool running = false;
  bool stopped = false;

  void handle(const httplib::Request& request, httplib::Response& response) {
    const std::string& path = request.path;
    if (path.starts_with("/api/")) {
      send(api->handle(api_request(request)), &response);
      return;
    }
    if (request.method == "GET") {
      if (const std::optional<AppFile> file = app_file(path)) {
        response.set_header("Cache-Control", "no-cache");
        response.set_header("X-Content-Type-Options", "nosniff");
        response.set_content(std::string(file->body), std::string(file->content_type).c_str());
        return;
      }
    }
    send(api_error(404, fmt::format("no page {} (the tool is at /)", path)), &response);
  }

  // Refuses what a page of another origin could send (see request_checks.h).
  httplib::Server::HandlerResponse check_origin(const httplib::Request& request,
                                                httplib::Response& response) const {
    const std::string host = request.get_header_value("Host");
    if (is_loopback_host(options.host) && !host_header_is_loopback(host)) {
      send(api_error(403, fmt::format("this server answers only pages from a loopback address, "
                                      "not Host \"{}\"",
                                      host)),
           &response);
      return httplib::Server::HandlerResponse::Handled;
    }
    if (request.method != "GET" && request.has_header("Origin") &&
        !origin_matches_host(request.get_header_value("Origin"), host)) {
      send(api_error(403, fmt::format("cross-origin request from \"{}\" refused",
                                      request.get_header_value("Origin"))),
           &response);
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  }
};

AuthoringServer::AuthoringServer(AuthoringApi* api, ServeOptions options)
    : impl_(std::make_unique<Impl>()) {
  impl_->api = api;
  impl_->options = std::move(options);
  httplib::Server& server = impl_->server;
  Impl* impl = impl_.get();
  server.new_task_queue = [] { return new httplib::ThreadPool(kThreads); };
  server.set_payload_max_length(api->limits().max_body_bytes);
  // A client that announces more than it sends holds a thread until the read times out.
  server.set_read_timeout(5);
  server.set_write_timeout(10);
  server.set_keep_alive_timeout(5);
  server.set_pre_routing_handler(
      [impl](const httplib::Request& request, httplib::Response& response) {
        return impl->check_origin(request, response);
      });
  const auto handler = [impl](const httplib::Request& request, httplib::Response& response) {
    impl->handle(request, response);
  };
  server.Get(".*", handler);
  server.Post(".*", handler);
  server.Put(".*", handler);
  server.Patch(".*", handler);
  server.Delete(".*", handler);
  server.Options(".*", handler);
  // What httplib answers itself (malformed requests, bodies over the limit) gets a JSON body too.
  server.set_error_handler([](const httplib::Request&, httplib::Response& response) {
    if (response.body.empty()) {
      send(api_error(response.status, status_text(response.status)), &response);
    }
  });
  server.set_exception_handler(
      [](const httplib::Request&, httplib::Response& response, std::exception_ptr error) {
        std::string what = "unknown exception";
        try {
          std::rethrow_exception(error);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        send(api_error(500, "internal error: " + what), &response);
      });
  server.set_logger([impl](const httplib::Request& request, const httplib::Response& response) {
    if (!impl->options.on_request) return;
    impl->options.on_request(request.method, request.target, response.status);
  });
}

AuthoringServer::~AuthoringServer() { stop(); }

int AuthoringServer::bind() {
  const ServeOptions& o = impl_->options;
  if (o.port < 0 || o.port > 65535) {
    throw Error(fmt::format("port {} is out of range (0..65535; 0 picks a free one)", o.port));
  }
  int port = -1;
  if (o.port == 0) {
    port = impl_->server.bind_to_any_port(o.host);
  } else if (impl_->server.bind_to_port(o.host, o.port)) {
    port = o.port;
  }
  if (port <= 0) {
    throw Error(fmt::format(
        "cannot listen on {}:{} (is the port in use, or {} not an address of this machine?)",
        o.host, o.port, o.host));
  }
  impl_->port = port;
  return port;
}

void AuthoringServer::run() {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (impl_->stopped) return;
    impl_->running = true;
  }
  impl_->server.listen_after_bind();
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->running = false;
}

void AuthoringServer::stop() {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->stopped = true;
    if (!impl_->running) return;
  }
  // run() may be between setting `running` and httplib marking itself as running, when a stop
  // would be lost; wait for the latter (or for run() to end).
  while (!impl_->server.is_running()) {
    {
      std::lock_guard<std::mutex> lock(impl_->mutex);
      if (!impl_->running) return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  impl_->server.stop();
}

}  // namespace mib
