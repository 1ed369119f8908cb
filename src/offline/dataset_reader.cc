// DatasetReader: validation and memory-mapped random access (dataset_file.h).
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>

#include "dataset_header_json.h"
#include "mib/offline/dataset_file.h"
#include "mib/offline/error.h"

namespace mib {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the dataset format stores little-endian floats; add byte swapping for this host");

uint32_t get_u32(const unsigned char* in) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(in[i]) << (8 * i);
  return v;
}

uint64_t get_u64(const unsigned char* in) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(in[i]) << (8 * i);
  return v;
}

std::string hex32(uint32_t v) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08x", v);
  return text;
}

}  // namespace

DatasetReader::DatasetReader(const std::string& path, bool verify_checksum) : path_(path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw Error("cannot open " + path + ": " + std::strerror(errno));
  struct stat info {};
  if (::fstat(fd, &info) != 0 || !S_ISREG(info.st_mode)) {
    ::close(fd);
    throw Error("cannot read " + path + ": not a regular file");
  }
  const uint64_t size = static_cast<uint64_t>(info.st_size);
  if (size < static_cast<uint64_t>(kDatasetPreambleSize + kDatasetTrailerSize)) {
    ::close(fd);
    throw Error(path + ": truncated dataset file: " + std::to_string(size) +
                " bytes, a dataset file has at least " +
                std::to_string(kDatasetPreambleSize + kDatasetTrailerSize));
  }
  map_size_ = static_cast<size_t>(size);
  map_ = ::mmap(nullptr, map_size_, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (map_ == MAP_FAILED) {
    map_ = nullptr;
    throw Error("cannot map " + path + ": " + std::strerror(errno));
  }
  try {
    const auto* bytes = static_cast<const unsigned char*>(map_);
    if (std::memcmp(bytes, "MIBDATA", 8) != 0) {
      throw Error(path + ": not a mib dataset file (no \"MIBDATA\" magic at the start)");
    }
    const uint32_t version = get_u32(bytes + 8);
    if (version != kDatasetFormatVersion) {
      throw Error(path + ": unsupported dataset format version " + std::to_string(version) +
                  " (this mib reads version " + std::to_string(kDatasetFormatVersion) +
                  "); rebuild it with mib prepare");
    }
    const uint64_t input_size = get_u32(bytes + 16);
    const uint64_t output_size = get_u32(bytes + 20);
    const unsigned char* trailer = bytes + size - kDatasetTrailerSize;
    if (std::memcmp(trailer + 28, "END", 4) != 0) {
      throw Error(path + ": truncated or incomplete dataset file (" + std::to_string(size) +
                  " bytes, no trailer at the end): rebuild it with mib prepare");
    }
    const uint64_t json_offset = get_u64(trailer);
    const uint64_t json_size = get_u64(trailer + 8);
    const uint64_t samples = get_u64(trailer + 16);
    const uint64_t row_bytes = 4 * (input_size + output_size);
    const uint64_t body = size - kDatasetPreambleSize - kDatasetTrailerSize;
    // Checked without overflow: every term is bounded by the file size first.
    if (row_bytes == 0 || samples > body / row_bytes || json_size > body ||
        json_offset != kDatasetPreambleSize + samples * row_bytes ||
        json_offset + json_size + kDatasetTrailerSize != size) {
      throw Error(path + ": truncated or inconsistent dataset file: " + std::to_string(size) +
                  " bytes, the trailer announces " + std::to_string(samples) + " rows of " +
                  std::to_string(row_bytes) + " bytes and a " + std::to_string(json_size) +
                  "-byte header");
    }
    if (verify_checksum) {
      const uint32_t stored = get_u32(trailer + 24);
      const uint32_t computed = crc32(bytes, size - 8);
      if (stored != computed) {
        throw Error(path + ": checksum mismatch (stored " + hex32(stored) + ", computed " +
                    hex32(computed) + "): the file is corrupt");
      }
    }
    header_json_.assign(reinterpret_cast<const char*>(bytes + json_offset), json_size);
    header_ = internal::parse_dataset_header(header_json_, path);
    layout_ = FeatureLayout(header_.dims);
    if (static_cast<uint64_t>(header_.samples) != samples ||
        static_cast<uint64_t>(layout_.input_size()) != input_size ||
        static_cast<uint64_t>(layout_.output_size()) != output_size) {
      throw Error(path + ": the header's shapes do not match the file's rows");
    }
    rows_ = reinterpret_cast<const float*>(bytes + kDatasetPreambleSize);
    row_floats_ = static_cast<long long>(input_size + output_size);
  } catch (...) {
    ::munmap(map_, map_size_);
    map_ = nullptr;
    throw;
  }
}

DatasetReader::~DatasetReader() {
  if (map_ != nullptr) ::munmap(map_, map_size_);
}

int DatasetReader::sequence_of(long long i) const {
  const auto& sequences = header_.sequences;
  // The last sequence starting at or before i (empty sequences are skipped by upper_bound).
  auto it = std::upper_bound(
      sequences.begin(), sequences.end(), i,
      [](long long sample, const DatasetSequence& s) { return sample < s.first_sample; });
  if (it == sequences.begin()) return -1;
  --it;
  while (it != sequences.begin() && it->samples == 0) --it;
  return static_cast<int>(it - sequences.begin());
}

std::vector<int> DatasetReader::sequence_ids() const {
  std::vector<int> ids(static_cast<size_t>(header_.samples));
  for (size_t s = 0; s < header_.sequences.size(); ++s) {
    const DatasetSequence& seq = header_.sequences[s];
    std::fill_n(ids.begin() + seq.first_sample, seq.samples, static_cast<int>(s));
  }
  return ids;
}

}  // namespace mib
