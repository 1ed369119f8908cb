// The HTTP side of `mib serve`: the authoring tool's page and its files (compiled into mib) at /,
// the JSON API (AuthoringApi) under /api/. Built on cpp-httplib, which stays inside this layer's
// sources.
//
// Requests are answered by a pool of threads. Bodies over the API's limit are refused (413) before
// they are read in full; malformed requests, unknown routes and errors all get a JSON
// {"error": ...} body. A server bound to a loopback address refuses requests whose Host header is
// not a loopback name, and cross-origin POSTs (request_checks.h).
#ifndef MIB_SERVER_HTTP_SERVER_H_
#define MIB_SERVER_HTTP_SERVER_H_

#include <functional>
#include <memory>
#include <string>

#include "mib/server/authoring_api.h"

namespace mib {

struct ServeOptions {
  std::string host = "127.0.0.1";
  int port = 8080;  // 0: any free port (bind() returns it)
  // Called after each request with its method, path (and query) and status; e.g. to log them.
  // Called from the serving threads.
  std::function<void(const std::string&, const std::string&, int)> on_request;
};

class AuthoringServer {
 public:
  // `api` must outlive the server.
  AuthoringServer(AuthoringApi* api, ServeOptions options);
  ~AuthoringServer();
  AuthoringServer(const AuthoringServer&) = delete;
  AuthoringServer& operator=(const AuthoringServer&) = delete;

  // Binds the listening socket and returns its port. Throws Error when the address cannot be
  // bound (a bad host, a port in use or not allowed).
  int bind();
  // Answers requests until stop(); call after bind().
  void run();
  // Stops run() from any thread (or before it starts).
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mib

#endif  // MIB_SERVER_HTTP_SERVER_H_
