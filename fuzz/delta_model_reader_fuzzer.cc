// libFuzzer target for the residual interpolation model reader (parse_delta_model, what
// read_delta_model runs on a file's bytes).
//
// As model_reader_fuzzer: each input is tried as a file of its own and as edits to a valid small
// model file whose size field and CRC-32 are then made to match, so that the checks behind the
// checksum are fuzzed too. Nothing may crash; an accepted model must pass validate_delta_model().
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "mib/core/crc32.h"
#include "mib/runtime/delta_model.h"

namespace {

[[noreturn]] void violated(const char* what) {
  std::fprintf(stderr, "delta_model_reader_fuzzer: %s\n", what);
  std::abort();
}

const std::vector<uint8_t>& seed_file() {
  static const std::vector<uint8_t> bytes = [] {
    mib::DeltaModel model;
    model.shape.num_joints = 3;
    model.shape.context_frames = 2;
    model.shape.control_points = 2;
    model.shape.min_length = 2;
    model.shape.max_length = 9;
    model.joint_names = {"Hips", "Spine", "Head"};
    model.parents = {-1, 0, 1};
    const int in = model.shape.input_size(), out = model.shape.output_size();
    // Two networks, their weights as int8 (codes and row ranges): every part of the format.
    for (int n = 0; n < 2; ++n) {
      mib::DeltaNetwork network;
      network.input_mean = Eigen::VectorXf::Zero(in);
      network.input_std = Eigen::VectorXf::Ones(in);
      network.layers.push_back(
          {Eigen::MatrixXf::Constant(4, in, 0.01f * (n + 1)), Eigen::VectorXf::Zero(4)});
      network.layers.push_back(
          {Eigen::MatrixXf::Constant(out, 4, 0.02f), Eigen::VectorXf::Zero(out)});
      network.output_scale = Eigen::VectorXf::Ones(out);
      model.networks.push_back(std::move(network));
    }
    model.weight_precision = mib::WeightPrecision::kInt8;
    model.metadata_json = "{}";
    if (!mib::validate_delta_model(model).empty()) violated("the seed model is inconsistent");
    return mib::serialize_delta_model(model);
  }();
  return bytes;
}

void put_le(std::vector<uint8_t>& bytes, size_t offset, uint64_t value, int n) {
  for (int i = 0; i < n; ++i) bytes[offset + i] = static_cast<uint8_t>(value >> (8 * i));
}

void check(const uint8_t* data, size_t size) {
  mib::DeltaModel model;
  std::string error;
  if (mib::parse_delta_model(data, size, "fuzz", &model, &error)) {
    if (!mib::validate_delta_model(model).empty()) violated("accepted an inconsistent model");
  } else if (error.rfind("fuzz: ", 0) != 0) {
    violated("the message does not name the file");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  check(data, size);
  // Edits: (u16 offset, u8 value) triples; a trailing byte, if any, shortens the file.
  std::vector<uint8_t> bytes = seed_file();
  for (size_t i = 0; i + 3 <= size; i += 3) {
    const size_t offset =
        (static_cast<size_t>(data[i]) | static_cast<size_t>(data[i + 1]) << 8) % (bytes.size() - 4);
    bytes[offset] = data[i + 2];
  }
  if (size % 3 != 0) bytes.resize(bytes.size() - std::min<size_t>(data[size - 1], 200));
  if (bytes.size() >= 24) {
    put_le(bytes, 12, bytes.size(), 8);  // after the magic and the version
    put_le(bytes, bytes.size() - 4, mib::crc32(bytes.data(), bytes.size() - 4), 4);
  }
  check(bytes.data(), bytes.size());
  return 0;
}
