#include "mib/server/request_checks.h"

#include <arpa/inet.h>
#include <fmt/core.h>

#include <algorithm>
#include <cctype>
#include <cstring>

#include "mib/offline/error.h"

namespace mib {
namespace {

std::string lower(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// The host of a Host header without its port and IPv6 brackets; empty when malformed.
std::string header_host(std::string_view header) {
  if (header.starts_with("[")) {
    const size_t close = header.find(']');
    if (close == std::string_view::npos) return {};
    const std::string_view rest = header.substr(close + 1);
    if (!rest.empty() && !rest.starts_with(":")) return {};
    return std::string(header.substr(1, close - 1));
  }
  const size_t colon = header.find(':');
  if (colon != std::string_view::npos && header.find(':', colon + 1) != std::string_view::npos) {
    return {};  // an IPv6 address must be bracketed
  }
  return std::string(header.substr(0, colon));
}

}  // namespace

QueryParams::QueryParams(const std::vector<std::pair<std::string, std::string>>& query,
                         std::initializer_list<const char*> allowed) {
  for (const auto& [name, value] : query) {
    // Compared through a plain reference: clang 14 (the sanitizer build) cannot capture a
    // structured binding in a lambda.
    const std::string& key = name;
    const bool known =
        std::any_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; });
    if (!known) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      throw Error(fmt::format("unknown query parameter \"{}\" ({})", name,
                              list.empty() ? "this route takes none" : "expected " + list));
    }
    if (optional(name.c_str())) {
      throw Error(fmt::format("query parameter \"{}\" is given more than once", name));
    }
    values_.emplace_back(name, value);
  }
}

std::optional<std::string> QueryParams::optional(const char* name) const {
  for (const auto& [key, value] : values_) {
    if (key == name) return value;
  }
  return std::nullopt;
}

const std::string& QueryParams::required(const char* name) const {
  for (const auto& [key, value] : values_) {
    if (key == name) return value;
  }
  throw Error(fmt::format("missing query parameter \"{}\"", name));
}

bool QueryParams::boolean(const char* name, bool fallback) const {
  const std::optional<std::string> value = optional(name);
  if (!value) return fallback;
  if (*value == "true" || *value == "1") return true;
  if (*value == "false" || *value == "0") return false;
  throw Error(
      fmt::format("query parameter \"{}\": expected true or false, got \"{}\"", name, *value));
}

std::string QueryParams::file_name(const char* name, const std::string& fallback) const {
  const std::optional<std::string> value = optional(name);
  if (!value) return fallback;
  const bool control = std::any_of(value->begin(), value->end(), [](char c) {
    return static_cast<unsigned char>(c) < 0x20 || c == 0x7f;
  });
  if (value->empty() || value->size() > 100 || control || *value == "." || *value == ".." ||
      value->find_first_of("/\\") != std::string::npos) {
    throw Error(
        fmt::format("query parameter \"{}\": expected a plain file name (no folders, at most 100 "
                    "characters), got \"{}\"",
                    name, *value));
  }
  return *value;
}

bool is_loopback_host(std::string_view host) {
  const std::string name = lower(host);
  if (name == "localhost") return true;
  unsigned char address[16];
  if (inet_pton(AF_INET, name.c_str(), address) == 1) return address[0] == 127;
  if (inet_pton(AF_INET6, name.c_str(), address) == 1) {
    return std::memcmp(address, &in6addr_loopback, sizeof(in6addr_loopback)) == 0;
  }
  return false;
}

bool host_header_is_loopback(std::string_view host_header) {
  const std::string host = header_host(host_header);
  return !host.empty() && is_loopback_host(host);
}

bool origin_matches_host(std::string_view origin, std::string_view host_header) {
  return lower(origin) == "http://" + lower(host_header);
}

}  // namespace mib
