// The dataset file (".mibdata"): the training pairs (X, Y) that `mib prepare` writes and the
// trainer reads, with everything needed to interpret them. docs/dataset_format.md is the full
// specification; in short, all integers and floats little-endian:
//
//   offset 0     preamble, 64 bytes: "MIBDATA\0", u32 version (1), u32 flags (0),
//                u32 input size, u32 output size, zero padding
//   offset 64    rows: N x (input size + output size) float32, row i = X_i then Y_i
//   json_offset  the JSON header (UTF-8): shapes, feature layout with per-dimension labels,
//                normalisation statistics, sequences, labels, profile, options, sources
//   end - 32     trailer: u64 json_offset, u64 json_size, u64 N, u32 CRC-32 of every byte before
//                it, "END\0"
//
// The header sits after the rows so that the writer streams rows straight into the file and
// only needs memory for the statistics: nothing grows with the number of samples. The file is
// written as "<path>.partial-<pid>" and renamed when complete, so a failed or interrupted build
// never leaves a file that looks valid.
#ifndef MIB_OFFLINE_DATASET_FILE_H_
#define MIB_OFFLINE_DATASET_FILE_H_

#include <Eigen/Core>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "mib/core/crc32.h"
#include "mib/core/feature_layout.h"

namespace mib {

inline constexpr uint32_t kDatasetFormatVersion = 1;
inline constexpr int kDatasetPreambleSize = 64;
inline constexpr int kDatasetTrailerSize = 32;

// One clip, or its mirror: a contiguous run of samples.
struct DatasetSequence {
  int source = -1;  // index into DatasetHeader::sources
  bool mirrored = false;
  long long first_sample = 0;
  long long samples = 0;
  int frames = 0;    // frames of the clip at the dataset's frame rate
  int content = -1;  // index into content_labels, -1 when the clip has no label
  int style = -1;    // index into style_labels, -1 when the clip has no label
};

// How the samples were made (recorded so that a dataset can be rebuilt and compared).
struct DatasetBuildRecord {
  std::string split;        // "train", "test" or "all"
  double offset_min = 1.0;  // target offset range, frames
  double offset_max = 60.0;
  std::string offset_policy;  // what happens near the clip end (docs/dataset_format.md)
  uint64_t seed = 0;
  std::string phases;  // the phase folder, or "none"
  bool mirror = true;
  bool styles = false;
  double target_velocity_dropout = 0.0;
};

struct DatasetHeader {
  long long samples = 0;
  FeatureDims dims;
  std::vector<std::string> input_labels;   // one per input dimension
  std::vector<std::string> output_labels;  // one per output dimension
  // Per-dimension mean and population standard deviation (zeros replaced by 1).
  std::vector<float> input_mean, input_std, output_mean, output_std;
  std::vector<std::string> bones;           // posture bone names (J)
  std::vector<int> bone_joints;             // their skeleton joint indices
  std::vector<std::string> contacts;        // contact sensor bone names (C)
  std::vector<std::string> style_labels;    // the S styles of the one-hot (when dims.styles > 0)
  std::vector<std::string> content_labels;  // content classes, for evaluation by class
  std::string profile;  // the profile's name
  // The whole profile as JSON (profile_io.h) and the skeleton of the clips as a BVH file with one
  // rest frame, so that a model trained on the dataset can describe its character. Empty in files
  // written before they were added.
  std::string profile_json;
  std::string skeleton_bvh;
  double frame_rate = 30.0;
  DatasetBuildRecord build;
  std::vector<std::string> sources;  // clip files
  std::vector<DatasetSequence> sequences;
};

// Streams rows into a new dataset file and accumulates their statistics (Welford, double).
// Throws Error on I/O failure. Destroying an unfinished writer removes its partial file.
class DatasetWriter {
 public:
  DatasetWriter(const std::string& path, const FeatureLayout& layout);
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  // Appends one row: input_size() floats of X, output_size() of Y.
  void append(const float* x, const float* y);
  long long samples() const { return samples_; }
  const FeatureLayout& layout() const { return layout_; }

  // Fills the header's shapes, layout and statistics (the rest is the caller's), writes header
  // and trailer and renames the file into place.
  void finish(DatasetHeader header);

 private:
  void write(const void* data, size_t size);

  std::string path_;
  std::string partial_path_;
  FeatureLayout layout_;
  std::FILE* file_ = nullptr;
  Crc32 crc_;
  uint64_t bytes_ = 0;
  long long samples_ = 0;
  Eigen::ArrayXd mean_, m2_, row_, delta_;
  std::vector<char> buffer_;
};

// Mean and population standard deviation with zeros (below 1e-6, i.e. constant up to float
// rounding) replaced by 1, so that normalising never divides by zero.
void normalisation_stats(const Eigen::ArrayXd& mean, const Eigen::ArrayXd& m2, long long count,
                         std::vector<float>* mean_out, std::vector<float>* std_out);

// A dataset file opened for reading: validated, memory-mapped, with random access to rows.
// Throws Error naming the file when it is not a dataset file, has another version, is truncated
// or its checksum does not match.
class DatasetReader {
 public:
  // `verify_checksum` reads the whole file once (seconds for gigabytes); the trainer can skip it
  // on files it has checked before.
  explicit DatasetReader(const std::string& path, bool verify_checksum = true);
  ~DatasetReader();
  DatasetReader(const DatasetReader&) = delete;
  DatasetReader& operator=(const DatasetReader&) = delete;

  const DatasetHeader& header() const { return header_; }
  const std::string& header_json() const { return header_json_; }
  const FeatureLayout& layout() const { return layout_; }
  long long samples() const { return header_.samples; }
  int input_size() const { return layout_.input_size(); }
  int output_size() const { return layout_.output_size(); }

  // Row i (0 <= i < samples()), pointing into the mapped file.
  const float* input_row(long long i) const { return rows_ + i * row_floats_; }
  const float* output_row(long long i) const { return rows_ + i * row_floats_ + input_size(); }
  Eigen::Map<const Eigen::VectorXf> input(long long i) const {
    return Eigen::Map<const Eigen::VectorXf>(input_row(i), input_size());
  }
  Eigen::Map<const Eigen::VectorXf> output(long long i) const {
    return Eigen::Map<const Eigen::VectorXf>(output_row(i), output_size());
  }
  // The sequence (index into header().sequences) that sample i belongs to.
  int sequence_of(long long i) const;
  // sequence_of(i) for every sample.
  std::vector<int> sequence_ids() const;

 private:
  std::string path_;
  DatasetHeader header_;
  std::string header_json_;
  FeatureLayout layout_;
  void* map_ = nullptr;
  size_t map_size_ = 0;
  const float* rows_ = nullptr;
  long long row_floats_ = 0;
};

}  // namespace mib

#endif  // MIB_OFFLINE_DATASET_FILE_H_
