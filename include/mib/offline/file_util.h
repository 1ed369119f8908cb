// Small file helpers shared by the readers and writers.
#ifndef MIB_OFFLINE_FILE_UTIL_H_
#define MIB_OFFLINE_FILE_UTIL_H_

#include <string>
#include <string_view>

namespace mib {

// The whole content of a file; throws Error naming the path if it cannot be read.
std::string read_file(const std::string& path);

// Writes `content` to `path` through a temporary file in the same folder and a rename, so readers
// never see a partial file and an existing file survives a failed write. Throws Error on failure.
void write_file_atomically(const std::string& path, std::string_view content);

}  // namespace mib

#endif  // MIB_OFFLINE_FILE_UTIL_H_
