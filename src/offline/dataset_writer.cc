// DatasetWriter: rows streamed into "<path>.partial-<pid>", header and trailer appended at the end,
// then a rename (dataset_file.h).
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <utility>

#include "dataset_header_json.h"
#include "mib/offline/dataset_file.h"
#include "mib/offline/error.h"

namespace mib {
namespace {

// Rows are written as the host's float32 bytes; the format is little-endian.
static_assert(std::endian::native == std::endian::little,
              "the dataset format stores little-endian floats; add byte swapping for this host");

void put_u32(unsigned char* out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out[i] = static_cast<unsigned char>(v >> (8 * i));
}

void put_u64(unsigned char* out, uint64_t v) {
  for (int i = 0; i < 8; ++i) out[i] = static_cast<unsigned char>(v >> (8 * i));
}

}  // namespace

void normalisation_stats(const Eigen::ArrayXd& mean, const Eigen::ArrayXd& m2, long long count,
                         std::vector<float>* mean_out, std::vector<float>* std_out) {
  const Eigen::Index n = mean.size();
  mean_out->resize(n);
  std_out->resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double variance = count > 0 ? m2[i] / static_cast<double>(count) : 0.0;
    const double deviation = std::sqrt(std::max(variance, 0.0));
    (*mean_out)[i] = count > 0 ? static_cast<float>(mean[i]) : 0.0f;
    (*std_out)[i] = deviation < 1e-6 ? 1.0f : static_cast<float>(deviation);
  }
}

DatasetWriter::DatasetWriter(const std::string& path, const FeatureLayout& layout)
    : path_(path), layout_(layout) {
  partial_path_ = path + ".partial-" + std::to_string(::getpid());
  file_ = std::fopen(partial_path_.c_str(), "wb");
  if (file_ == nullptr) throw Error("cannot write " + path + ": " + std::strerror(errno));
  buffer_.resize(1 << 20);
  std::setvbuf(file_, buffer_.data(), _IOFBF, buffer_.size());
  const Eigen::Index dims = layout_.input_size() + layout_.output_size();
  mean_ = Eigen::ArrayXd::Zero(dims);
  m2_ = Eigen::ArrayXd::Zero(dims);
  row_.resize(dims);
  delta_.resize(dims);
  unsigned char preamble[kDatasetPreambleSize] = {};
  std::memcpy(preamble, "MIBDATA", 8);  // with its terminating zero
  put_u32(preamble + 8, kDatasetFormatVersion);
  put_u32(preamble + 12, 0);  // flags
  put_u32(preamble + 16, static_cast<uint32_t>(layout_.input_size()));
  put_u32(preamble + 20, static_cast<uint32_t>(layout_.output_size()));
  write(preamble, sizeof preamble);
}

DatasetWriter::~DatasetWriter() {
  if (file_ != nullptr) {
    std::fclose(file_);
    std::error_code ec;
    std::filesystem::remove(partial_path_, ec);
  }
}

void DatasetWriter::write(const void* data, size_t size) {
  if (std::fwrite(data, 1, size, file_) != size) {
    throw Error("cannot write " + path_ + ": " + std::strerror(errno));
  }
  crc_.update(data, size);
  bytes_ += size;
}

void DatasetWriter::append(const float* x, const float* y) {
  const int in = layout_.input_size();
  const int out = layout_.output_size();
  write(x, sizeof(float) * in);
  write(y, sizeof(float) * out);
  // Welford's update in double: stable over millions of rows whatever the values' offsets.
  for (int i = 0; i < in; ++i) row_[i] = x[i];
  for (int i = 0; i < out; ++i) row_[in + i] = y[i];
  ++samples_;
  delta_ = row_ - mean_;
  mean_ += delta_ / static_cast<double>(samples_);
  m2_ += delta_ * (row_ - mean_);
}

void DatasetWriter::finish(DatasetHeader header) {
  const int in = layout_.input_size();
  const int out = layout_.output_size();
  header.samples = samples_;
  header.dims = layout_.dims();
  if (header.input_labels.size() != static_cast<size_t>(in) ||
      header.output_labels.size() != static_cast<size_t>(out)) {
    throw Error("cannot write " + path_ + ": the labels do not match the layout");
  }
  normalisation_stats(mean_.head(in), m2_.head(in), samples_, &header.input_mean,
                      &header.input_std);
  normalisation_stats(mean_.tail(out), m2_.tail(out), samples_, &header.output_mean,
                      &header.output_std);
  const std::string json = internal::format_dataset_header(header);
  const uint64_t json_offset = bytes_;
  write(json.data(), json.size());
  unsigned char trailer[kDatasetTrailerSize] = {};
  put_u64(trailer, json_offset);
  put_u64(trailer + 8, json.size());
  put_u64(trailer + 16, static_cast<uint64_t>(samples_));
  write(trailer, 24);
  put_u32(trailer + 24, crc_.value());
  std::memcpy(trailer + 28, "END", 4);
  if (std::fwrite(trailer + 24, 1, 8, file_) != 8) {
    throw Error("cannot write " + path_ + ": " + std::strerror(errno));
  }
  std::FILE* file = std::exchange(file_, nullptr);
  bool ok = std::fflush(file) == 0;
  std::string reason = ok ? std::string() : std::strerror(errno);
  if (std::fclose(file) != 0 && ok) {
    ok = false;
    reason = std::strerror(errno);
  }
  std::error_code ec;
  if (ok) {
    std::filesystem::rename(partial_path_, path_, ec);
    if (!ec) return;
    reason = ec.message();
  }
  std::filesystem::remove(partial_path_, ec);
  throw Error("cannot write " + path_ + ": " + reason);
}

}  // namespace mib
