// Reading a whole file into memory, and writing one so that the old file survives any failure
// (through "<path>.partial-<pid>", renamed over it at the end). Private to mib_runtime; the
// model files of runtime/model.h and runtime/delta_model.h share them.
#ifndef MIB_SRC_RUNTIME_WHOLE_FILE_H_
#define MIB_SRC_RUNTIME_WHOLE_FILE_H_

#include <cstdint>
#include <string>
#include <vector>

namespace mib {

// False (and "<path>: cannot open: ..." or similar in *error) when `path` is not a readable
// regular file.
bool read_whole_file(const std::string& path, std::vector<uint8_t>* bytes, std::string* error);

// Writes `bytes` to `path` through "<path>.partial-<pid>"; removes the partial file on failure.
bool write_file_through_partial(const std::string& path, const std::vector<uint8_t>& bytes,
                                std::string* error);

}  // namespace mib

#endif  // MIB_SRC_RUNTIME_WHOLE_FILE_H_
