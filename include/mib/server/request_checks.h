// Checks of what a request to `mib serve` carries besides its JSON body: query parameters (only
// the names a route takes, each once, of the right form) and the Host and Origin headers (a
// server bound to the loopback interface answers only pages of its own origin, so a web site that
// rebinds its name to 127.0.0.1 cannot read the data folders or drive the model).
#ifndef MIB_SERVER_REQUEST_CHECKS_H_
#define MIB_SERVER_REQUEST_CHECKS_H_

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mib {

class QueryParams {
 public:
  // Throws Error naming the parameter for one that is not in `allowed` or is given twice.
  QueryParams(const std::vector<std::pair<std::string, std::string>>& query,
              std::initializer_list<const char*> allowed);

  // Throws Error "missing query parameter ..." when absent.
  const std::string& required(const char* name) const;
  std::optional<std::string> optional(const char* name) const;
  // "true"/"false"/"1"/"0"; `fallback` when absent. Throws Error for anything else.
  bool boolean(const char* name, bool fallback) const;
  // A plain file name (no folders, no control characters, at most 100 characters, not "." or
  // ".."), used to name a keys file in messages and a download; `fallback` when absent. Throws
  // Error otherwise.
  std::string file_name(const char* name, const std::string& fallback) const;

 private:
  std::vector<std::pair<std::string, std::string>> values_;
};

// Whether a --host value is a loopback address: "localhost", 127.x.y.z or "::1".
bool is_loopback_host(std::string_view host);

// Whether a Host header ("127.0.0.1:8080", "localhost", "[::1]:8080") names a loopback host.
bool host_header_is_loopback(std::string_view host_header);

// Whether an Origin header ("http://127.0.0.1:8080") is the origin of `host_header`, i.e. the
// page that sent the request was served by this server.
bool origin_matches_host(std::string_view origin, std::string_view host_header);

}  // namespace mib

#endif  // MIB_SERVER_REQUEST_CHECKS_H_
