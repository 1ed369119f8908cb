// Little-endian byte serialisation for the model file: a growing writer and a bounds-checked
// reader that never reads past its end and reports where and what it could not read.
//
// Private to mib_runtime. The byte order is fixed (little-endian) whatever the host's, by
// assembling values from bytes.
#ifndef MIB_SRC_RUNTIME_BYTE_BUFFER_H_
#define MIB_SRC_RUNTIME_BYTE_BUFFER_H_

#include <bit>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace mib {

class ByteWriter {
 public:
  void u8(uint8_t v) { bytes_.push_back(v); }
  void u16(uint16_t v) { put(v, 2); }
  void u32(uint32_t v) { put(v, 4); }
  void u64(uint64_t v) { put(v, 8); }
  void i32(int32_t v) { u32(static_cast<uint32_t>(v)); }
  void f32(float v) { u32(std::bit_cast<uint32_t>(v)); }
  void f64(double v) { u64(std::bit_cast<uint64_t>(v)); }
  void boolean(bool v) { u8(v ? 1 : 0); }
  // u32 byte count, then the bytes (no terminator).
  void string(std::string_view s) {
    u32(static_cast<uint32_t>(s.size()));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  // Overwrites 4 or 8 bytes written before (sizes known only at the end).
  void patch_u32(size_t offset, uint32_t v) { patch(offset, v, 4); }
  void patch_u64(size_t offset, uint64_t v) { patch(offset, v, 8); }

  size_t size() const { return bytes_.size(); }
  const std::vector<uint8_t>& bytes() const { return bytes_; }
  void reserve(size_t n) { bytes_.reserve(n); }

 private:
  void put(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) bytes_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void patch(size_t offset, uint64_t v, int n) {
    for (int i = 0; i < n; ++i) bytes_[offset + i] = static_cast<uint8_t>(v >> (8 * i));
  }
  std::vector<uint8_t> bytes_;
};

// Every read names what it reads; the first failure keeps a message such as "truncated at byte
// 120 reading joint 3 name (8 bytes needed, 5 left)" and later reads fail too.
class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  bool u8(uint8_t* v, std::string_view what) {
    const uint8_t* p = take(1, what);
    if (p == nullptr) return false;
    *v = p[0];
    return true;
  }
  bool u16(uint16_t* v, std::string_view what) { return get(v, what); }
  bool u32(uint32_t* v, std::string_view what) { return get(v, what); }
  bool u64(uint64_t* v, std::string_view what) { return get(v, what); }
  bool i32(int32_t* v, std::string_view what) {
    uint32_t u = 0;
    if (!u32(&u, what)) return false;
    *v = static_cast<int32_t>(u);
    return true;
  }
  bool f32(float* v, std::string_view what) {
    uint32_t u = 0;
    if (!u32(&u, what)) return false;
    *v = std::bit_cast<float>(u);
    return true;
  }
  bool f64(double* v, std::string_view what) {
    uint64_t u = 0;
    if (!u64(&u, what)) return false;
    *v = std::bit_cast<double>(u);
    return true;
  }
  bool boolean(bool* v, std::string_view what) {
    uint8_t u = 0;
    if (!u8(&u, what)) return false;
    if (u > 1) return fail(std::string(what) + " is " + std::to_string(u) + ", expected 0 or 1");
    *v = u != 0;
    return true;
  }
  bool string(std::string* s, std::string_view what) {
    uint32_t n = 0;
    if (!u32(&n, what)) return false;
    const uint8_t* p = take(n, what);
    if (p == nullptr) return false;
    s->assign(reinterpret_cast<const char*>(p), n);
    return true;
  }
  // A count of items that take at least `min_item_bytes` each: more than the remaining bytes can
  // hold is an error before anything is allocated for them.
  bool count(uint32_t* n, size_t min_item_bytes, std::string_view what) {
    if (!u32(n, what)) return false;
    if (min_item_bytes > 0 && *n > remaining() / min_item_bytes) {
      return fail(std::string(what) + " is " + std::to_string(*n) + ", more than the " +
                  std::to_string(remaining()) + " bytes left can hold");
    }
    return true;
  }
  // `n` raw bytes; null (and an error) if fewer remain.
  const uint8_t* take(size_t n, std::string_view what) {
    if (!ok()) return nullptr;
    if (n > remaining()) {
      fail("truncated: " + std::string(what) + " needs " + std::to_string(n) + " bytes, " +
           std::to_string(remaining()) + " left");
      return nullptr;
    }
    const uint8_t* p = data_ + offset_;
    offset_ += n;
    return p;
  }

  // Records the first error, prefixed with the byte offset where it happened; returns false.
  bool fail(const std::string& message) {
    if (ok()) error_ = "at byte " + std::to_string(offset_) + ": " + message;
    return false;
  }

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  size_t offset() const { return offset_; }
  size_t remaining() const { return size_ - offset_; }

 private:
  template <typename T>
  bool get(T* v, std::string_view what) {
    const uint8_t* p = take(sizeof(T), what);
    if (p == nullptr) return false;
    uint64_t u = 0;
    for (size_t i = 0; i < sizeof(T); ++i) u |= static_cast<uint64_t>(p[i]) << (8 * i);
    *v = static_cast<T>(u);
    return true;
  }

  const uint8_t* data_;
  size_t size_;
  size_t offset_ = 0;
  std::string error_;
};

}  // namespace mib

#endif  // MIB_SRC_RUNTIME_BYTE_BUFFER_H_
