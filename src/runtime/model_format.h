// Private constants of the model file (docs/model_format.md has the whole byte layout).
#ifndef MIB_SRC_RUNTIME_MODEL_FORMAT_H_
#define MIB_SRC_RUNTIME_MODEL_FORMAT_H_

#include <cstddef>

namespace mib {

inline constexpr char kModelMagic[8] = {'M', 'I', 'B', 'M', 'O', 'D', 'E', 'L'};
// magic, u32 format version, u32 precision code, u64 file size (trailer included).
inline constexpr size_t kModelHeaderSize = 24;
inline constexpr size_t kModelFileSizeOffset = 16;
// u32 CRC-32 of every byte before it.
inline constexpr size_t kModelTrailerSize = 4;

// Layer counts are bounded so that a corrupt count is rejected by name, not by running out of
// bytes much later.
inline constexpr unsigned kModelMaxLayers = 64;

}  // namespace mib

#endif  // MIB_SRC_RUNTIME_MODEL_FORMAT_H_
