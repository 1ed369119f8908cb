// CRC-32 (the IEEE 802.3 / zlib polynomial, reflected, initial value and final xor 0xFFFFFFFF),
// computed incrementally so that files of any size can be checked while they are streamed.
// crc32("123456789") == 0xCBF43926.
#ifndef MIB_CORE_CRC32_H_
#define MIB_CORE_CRC32_H_

#include <cstddef>
#include <cstdint>

namespace mib {

class Crc32 {
 public:
  void update(const void* data, size_t size);
  uint32_t value() const { return ~state_; }

 private:
  uint32_t state_ = 0xFFFFFFFFu;
};

uint32_t crc32(const void* data, size_t size);

}  // namespace mib

#endif  // MIB_CORE_CRC32_H_
