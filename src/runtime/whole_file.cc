#include "whole_file.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace mib {

bool read_whole_file(const std::string& path, std::vector<uint8_t>* out, std::string* error) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    *error = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  if (!S_ISREG(info.st_mode)) {
    *error = path + ": not a regular file";
    return false;
  }
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) {
    *error = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  std::vector<uint8_t>& bytes = *out;
  bool ok = std::fseek(file, 0, SEEK_END) == 0;
  const long end = ok ? std::ftell(file) : -1L;
  ok = ok && end >= 0 && std::fseek(file, 0, SEEK_SET) == 0;
  if (ok) {
    bytes.resize(static_cast<size_t>(end));
    ok = std::fread(bytes.data(), 1, bytes.size(), file) == bytes.size();
  }
  const int saved_errno = errno;
  std::fclose(file);
  if (!ok) {
    *error = path + ": cannot read: " + std::strerror(saved_errno);
    return false;
  }
  return true;
}

namespace {

std::string system_error(const std::string& what) { return what + ": " + std::strerror(errno); }

}  // namespace

// Writes `bytes` to `path` through "<path>.partial-<pid>"; removes the partial file on failure.
bool write_file_through_partial(const std::string& path, const std::vector<uint8_t>& bytes,
                                std::string* error) {
  const std::string partial = path + ".partial-" + std::to_string(static_cast<long>(getpid()));
  std::FILE* file = std::fopen(partial.c_str(), "wb");
  if (file == nullptr) {
    *error = path + ": " + system_error("cannot create " + partial);
    return false;
  }
  bool ok = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
  ok = std::fflush(file) == 0 && ok;
  std::string message = ok ? "" : system_error("cannot write " + partial);
  if (std::fclose(file) != 0 && ok) {
    ok = false;
    message = system_error("cannot close " + partial);
  }
  if (ok && std::rename(partial.c_str(), path.c_str()) != 0) {
    ok = false;
    message = system_error("cannot rename " + partial);
  }
  if (!ok) {
    std::remove(partial.c_str());
    *error = path + ": " + message;
  }
  return ok;
}

}  // namespace mib
