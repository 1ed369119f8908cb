// write_model(): serialises a RuntimeModel (docs/model_format.md) and writes it atomically.
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "byte_buffer.h"
#include "mib/core/crc32.h"
#include "mib/runtime/model.h"
#include "model_format.h"
#include "weight_precision.h"
#include "whole_file.h"

namespace mib {
namespace {

void write_vec3(ByteWriter& w, const Vec3& v) {
  for (int i = 0; i < 3; ++i) w.f64(v[i]);
}

void write_strings(ByteWriter& w, const std::vector<std::string>& strings) {
  w.u32(static_cast<uint32_t>(strings.size()));
  for (const std::string& s : strings) w.string(s);
}

void write_ints(ByteWriter& w, const std::vector<int>& values) {
  w.u32(static_cast<uint32_t>(values.size()));
  for (int v : values) w.i32(v);
}

void write_floats(ByteWriter& w, const Eigen::VectorXf& values) {
  w.u32(static_cast<uint32_t>(values.size()));
  for (Eigen::Index i = 0; i < values.size(); ++i) w.f32(values[i]);
}

void write_skeleton(ByteWriter& w, const Skeleton& skeleton) {
  w.u32(static_cast<uint32_t>(skeleton.num_joints()));
  for (const Joint& joint : skeleton.joints()) {
    w.string(joint.name);
    w.i32(joint.parent);
    write_vec3(w, joint.offset);
    w.boolean(joint.end_site.has_value());
    if (joint.end_site) write_vec3(w, *joint.end_site);
    w.u32(static_cast<uint32_t>(joint.channels.size()));
    for (Channel c : joint.channels) w.u8(static_cast<uint8_t>(c));
  }
}

void write_profile(ByteWriter& w, const SkeletonProfile& profile) {
  w.string(profile.name);
  w.string(profile.root_bone);
  w.u8(static_cast<uint8_t>(profile.facing));
  for (const std::string* s : {&profile.left_hip, &profile.right_hip, &profile.left_shoulder,
                               &profile.right_shoulder, &profile.neck}) {
    w.string(*s);
  }
  w.u32(static_cast<uint32_t>(profile.contacts.size()));
  for (const ContactBone& contact : profile.contacts) {
    w.string(contact.bone);
    w.boolean(contact.end_site);
    w.f64(contact.height_threshold);
    w.f64(contact.velocity_threshold);
  }
  w.u32(static_cast<uint32_t>(profile.mirror_pairs.size()));
  for (const auto& [left, right] : profile.mirror_pairs) {
    w.string(left);
    w.string(right);
  }
  w.i32(profile.mirror_axis);
  w.f64(profile.unit_scale);
  w.f64(profile.frame_rate);
}

void write_dims(ByteWriter& w, const FeatureDims& dims) {
  w.i32(dims.joints);
  w.i32(dims.contacts);
  w.i32(dims.phase_channels);
  w.i32(dims.styles);
  w.boolean(dims.goal_outputs);
}

// Shape, row-major weights in `precision` (int8: codes, then one float32 range per row), float32
// bias.
void write_dense(ByteWriter& w, const DenseLayer& layer, WeightPrecision precision) {
  const Eigen::Index rows = layer.weight.rows();
  const Eigen::Index cols = layer.weight.cols();
  w.u32(static_cast<uint32_t>(rows));
  w.u32(static_cast<uint32_t>(cols));
  if (precision == WeightPrecision::kInt8) {
    std::vector<float> ranges(static_cast<size_t>(rows));
    for (Eigen::Index r = 0; r < rows; ++r) {
      const float range = int8_row_range(layer.weight.row(r));
      ranges[static_cast<size_t>(r)] = range;
      for (Eigen::Index c = 0; c < cols; ++c) {
        w.u8(static_cast<uint8_t>(int8_code(layer.weight(r, c), range)));
      }
    }
    for (float range : ranges) w.f32(range);
    for (Eigen::Index r = 0; r < rows; ++r) w.f32(layer.bias[r]);
    return;
  }
  for (Eigen::Index r = 0; r < rows; ++r) {
    for (Eigen::Index c = 0; c < cols; ++c) {
      const float value = layer.weight(r, c);
      if (precision == WeightPrecision::kFloat32) {
        w.f32(value);
      } else {
        w.u16(narrow_weight(value, precision));
      }
    }
  }
  for (Eigen::Index r = 0; r < rows; ++r) w.f32(layer.bias[r]);
}

void write_weights(ByteWriter& w, const MoeWeights& weights, WeightPrecision precision) {
  write_ints(w, weights.gating_inputs);
  write_ints(w, weights.main_inputs);
  write_floats(w, weights.input_mean);
  write_floats(w, weights.input_std);
  write_floats(w, weights.output_mean);
  write_floats(w, weights.output_std);
  w.u32(static_cast<uint32_t>(weights.gating.size()));
  for (const DenseLayer& layer : weights.gating) write_dense(w, layer, precision);
  w.u32(static_cast<uint32_t>(weights.main.size()));
  for (const ExpertLayer& layer : weights.main) {
    w.u32(static_cast<uint32_t>(layer.experts.size()));
    for (const DenseLayer& expert : layer.experts) write_dense(w, expert, precision);
  }
}

size_t weight_count(const MoeWeights& weights) {
  size_t n = 0;
  for (const DenseLayer& layer : weights.gating) n += static_cast<size_t>(layer.weight.size());
  for (const ExpertLayer& layer : weights.main) {
    for (const DenseLayer& expert : layer.experts) n += static_cast<size_t>(expert.weight.size());
  }
  return n;
}

// Every count and string of the file is a u32.
bool fits_u32(const RuntimeModel& model) {
  constexpr size_t kMax = std::numeric_limits<uint32_t>::max();
  if (model.metadata_json.size() > kMax) return false;
  for (const Joint& joint : model.skeleton.joints()) {
    if (joint.name.size() > kMax) return false;
  }
  return weight_count(model.weights) <= kMax;
}

std::vector<uint8_t> serialize_model(const RuntimeModel& model, WeightPrecision precision) {
  ByteWriter w;
  w.reserve(kModelHeaderSize + weight_count(model.weights) * precision_bytes(precision) +
            model.metadata_json.size() + 65536);
  for (char c : kModelMagic) w.u8(static_cast<uint8_t>(c));
  // The oldest version that holds the model (model.h).
  const bool needs_flags = model.posture_residual;
  w.u32(needs_flags ? 2u : 1u);
  w.u32(precision_code(precision));
  w.u64(0);  // the file size, patched below
  write_skeleton(w, model.skeleton);
  write_profile(w, model.profile);
  write_dims(w, model.dims);
  if (needs_flags) w.u32(model.posture_residual ? 1u : 0u);  // output flags
  write_strings(w, model.bones);
  write_ints(w, model.bone_joints);
  write_strings(w, model.contacts);
  write_strings(w, model.style_labels);
  write_weights(w, model.weights, precision);
  w.string(model.metadata_json);
  w.patch_u64(kModelFileSizeOffset, w.size() + kModelTrailerSize);
  const uint32_t crc = crc32(w.bytes().data(), w.size());
  w.u32(crc);
  return w.bytes();
}

}  // namespace

bool write_model(const std::string& path, const RuntimeModel& model, WeightPrecision precision,
                 std::string* error) {
  if (std::string problem = validate_model(model); !problem.empty()) {
    *error = path + ": not writing an inconsistent model: " + problem;
    return false;
  }
  if (!fits_u32(model)) {
    *error = path + ": the model is too large for the file format";
    return false;
  }
  return write_file_through_partial(path, serialize_model(model, precision), error);
}

}  // namespace mib
