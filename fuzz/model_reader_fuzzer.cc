// libFuzzer target for the model reader (parse_model, what read_model runs on a file's bytes).
//
// Each input is tried twice: as a file of its own, and as edits to a valid model file (built once
// from the runtime tests' random model) whose size field and CRC-32 are then made to match, so
// that the structural checks behind the checksum are fuzzed too. Either may be rejected; nothing
// may crash, and a model that is accepted must pass validate_model().
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "mib/core/crc32.h"
#include "mib/runtime/model.h"
#include "runtime/model_test_support.h"

namespace {

[[noreturn]] void violated(const char* what) {
  std::fprintf(stderr, "model_reader_fuzzer: %s\n", what);
  std::abort();
}

const std::vector<uint8_t>& seed_file() {
  static const std::vector<uint8_t> bytes = [] {
    mib::test::TestModelShape shape;
    shape.experts = 2;
    shape.hidden = 3;
    shape.gating_hidden = 2;
    const std::string path = "/tmp/mib_model_reader_fuzzer_" + std::to_string(getpid()) + ".mib";
    std::string error;
    if (!mib::write_model(path, mib::test::make_test_model(shape, 1),
                          mib::WeightPrecision::kFloat16, &error)) {
      std::fprintf(stderr, "%s\n", error.c_str());
      violated("cannot write the seed model");
    }
    std::ifstream in(path, std::ios::binary);
    std::vector<uint8_t> file((std::istreambuf_iterator<char>(in)), {});
    std::remove(path.c_str());
    return file;
  }();
  return bytes;
}

void put_le(std::vector<uint8_t>& bytes, size_t offset, uint64_t value, int n) {
  for (int i = 0; i < n; ++i) bytes[offset + i] = static_cast<uint8_t>(value >> (8 * i));
}

void check(const uint8_t* data, size_t size) {
  mib::RuntimeModel model;
  std::string error;
  if (mib::parse_model(data, size, "fuzz", &model, &error)) {
    if (!mib::validate_model(model).empty()) violated("accepted an inconsistent model");
  } else if (error.rfind("fuzz: ", 0) != 0) {
    violated("the message does not name the file");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  check(data, size);
  // Edits: (u16 offset, u8 value) triples; a trailing byte, if any, shortens the file by up to
  // 255 bytes.
  std::vector<uint8_t> bytes = seed_file();
  for (size_t i = 0; i + 3 <= size; i += 3) {
    const size_t offset =
        (static_cast<size_t>(data[i]) | static_cast<size_t>(data[i + 1]) << 8) % (bytes.size() - 4);
    bytes[offset] = data[i + 2];
  }
  if (size % 3 != 0) bytes.resize(bytes.size() - std::min<size_t>(data[size - 1], 200));
  if (bytes.size() >= 28) {
    put_le(bytes, 16, bytes.size(), 8);
    put_le(bytes, bytes.size() - 4, mib::crc32(bytes.data(), bytes.size() - 4), 4);
  }
  check(bytes.data(), bytes.size());
  return 0;
}
