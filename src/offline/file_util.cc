#include "mib/offline/file_util.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "mib/offline/error.h"

namespace mib {

namespace {

std::string errno_text() { return std::strerror(errno); }

// A name beside `path` that no other writer (thread or process) picks at the same time, so that
// concurrent writes to one target never share a temporary file.
std::filesystem::path temporary_path_for(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  std::filesystem::path temporary = path;
  temporary += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  return temporary;
}

}  // namespace

std::string read_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw Error("cannot read " + path + ": is a directory");
  }
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) throw Error("cannot open " + path + ": " + errno_text());
  std::string content;
  // Size hint only: the loop below reads until end of file, so files that grow or lie about their
  // size (pipes, /proc) are still read completely.
  if (std::fseek(file, 0, SEEK_END) == 0) {
    const long size = std::ftell(file);
    if (size > 0) content.reserve(static_cast<std::size_t>(size));
    std::rewind(file);
  }
  char buffer[1 << 16];
  for (;;) {
    const std::size_t n = std::fread(buffer, 1, sizeof buffer, file);
    content.append(buffer, n);
    if (n < sizeof buffer) break;
  }
  const bool failed = std::ferror(file) != 0;
  const std::string reason = failed ? errno_text() : std::string();
  std::fclose(file);
  if (failed) throw Error("cannot read " + path + ": " + reason);
  return content;
}

void write_file_atomically(const std::string& path, std::string_view content) {
  const std::filesystem::path target(path);
  const std::filesystem::path temporary = temporary_path_for(target);
  std::FILE* file = std::fopen(temporary.c_str(), "wb");
  if (file == nullptr) throw Error("cannot write " + path + ": " + errno_text());
  bool ok = std::fwrite(content.data(), 1, content.size(), file) == content.size();
  ok = std::fflush(file) == 0 && ok;
  std::string reason = ok ? std::string() : errno_text();
  if (std::fclose(file) != 0 && ok) {
    ok = false;
    reason = errno_text();
  }
  std::error_code ec;
  if (ok) {
    std::filesystem::rename(temporary, target, ec);
    if (!ec) return;
    reason = ec.message();
  }
  std::filesystem::remove(temporary, ec);
  throw Error("cannot write " + path + ": " + reason);
}

}  // namespace mib
