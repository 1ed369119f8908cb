// read_model() and parse_model(): checks and decodes a model file (docs/model_format.md).
//
// Order of checks: size, magic, version, precision, declared size, CRC, then the structure (every
// count against the bytes left before anything is allocated), then validate_model(). The CRC
// catches corruption; the structural checks still guard against a file whose checksum was made
// to match (and against fuzzers, which patch it).
#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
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

bool read_vec3(ByteReader& r, Vec3* v, const std::string& what) {
  for (int i = 0; i < 3; ++i) {
    if (!r.f64(&(*v)[i], what)) return false;
  }
  return true;
}

bool read_strings(ByteReader& r, std::vector<std::string>* strings, const std::string& what) {
  uint32_t n = 0;
  if (!r.count(&n, 4, what + " count")) return false;
  strings->assign(n, std::string());
  for (uint32_t i = 0; i < n; ++i) {
    if (!r.string(&(*strings)[i], what + " " + std::to_string(i))) return false;
  }
  return true;
}

bool read_ints(ByteReader& r, std::vector<int>* values, const std::string& what) {
  uint32_t n = 0;
  if (!r.count(&n, 4, what + " count")) return false;
  values->assign(n, 0);
  for (uint32_t i = 0; i < n; ++i) {
    if (!r.i32(&(*values)[i], what)) return false;
  }
  return true;
}

bool read_floats(ByteReader& r, Eigen::VectorXf* values, const std::string& what) {
  uint32_t n = 0;
  if (!r.count(&n, 4, what + " size")) return false;
  values->resize(n);
  for (uint32_t i = 0; i < n; ++i) {
    if (!r.f32(&(*values)[i], what)) return false;
  }
  return true;
}

bool read_joint(ByteReader& r, Joint* joint, int index) {
  const std::string what = "joint " + std::to_string(index);
  if (!r.string(&joint->name, what + " name") || !r.i32(&joint->parent, what + " parent") ||
      !read_vec3(r, &joint->offset, what + " offset")) {
    return false;
  }
  bool has_end_site = false;
  if (!r.boolean(&has_end_site, what + " end-site flag")) return false;
  if (has_end_site) {
    Vec3 end_site;
    if (!read_vec3(r, &end_site, what + " end site")) return false;
    joint->end_site = end_site;
  }
  uint32_t channels = 0;
  if (!r.count(&channels, 1, what + " channel count")) return false;
  for (uint32_t c = 0; c < channels; ++c) {
    uint8_t code = 0;
    if (!r.u8(&code, what + " channel")) return false;
    if (code > static_cast<uint8_t>(Channel::kZrotation)) {
      return r.fail(what + " has an unknown channel code " + std::to_string(code));
    }
    joint->channels.push_back(static_cast<Channel>(code));
  }
  return true;
}

bool read_skeleton(ByteReader& r, Skeleton* skeleton) {
  uint32_t n = 0;
  // A joint takes at least 37 bytes: name length, parent, offset, end-site flag, channel count.
  if (!r.count(&n, 37, "joint count")) return false;
  std::vector<Joint> joints(n);
  for (uint32_t j = 0; j < n; ++j) {
    if (!read_joint(r, &joints[j], static_cast<int>(j))) return false;
  }
  *skeleton = Skeleton(std::move(joints));
  return true;
}

bool read_profile(ByteReader& r, SkeletonProfile* profile) {
  if (!r.string(&profile->name, "profile name") ||
      !r.string(&profile->root_bone, "profile root bone")) {
    return false;
  }
  uint8_t facing = 0;
  if (!r.u8(&facing, "profile facing method")) return false;
  if (facing > static_cast<uint8_t>(FacingMethod::kNeckHips)) {
    return r.fail("unknown facing method " + std::to_string(facing));
  }
  profile->facing = static_cast<FacingMethod>(facing);
  if (!r.string(&profile->left_hip, "profile left hip") ||
      !r.string(&profile->right_hip, "profile right hip") ||
      !r.string(&profile->left_shoulder, "profile left shoulder") ||
      !r.string(&profile->right_shoulder, "profile right shoulder") ||
      !r.string(&profile->neck, "profile neck")) {
    return false;
  }
  uint32_t contacts = 0;
  if (!r.count(&contacts, 21, "profile contact count")) return false;
  profile->contacts.assign(contacts, ContactBone{});
  for (ContactBone& contact : profile->contacts) {
    if (!r.string(&contact.bone, "profile contact bone") ||
        !r.boolean(&contact.end_site, "profile contact end-site flag") ||
        !r.f64(&contact.height_threshold, "profile contact height threshold") ||
        !r.f64(&contact.velocity_threshold, "profile contact velocity threshold")) {
      return false;
    }
  }
  uint32_t pairs = 0;
  if (!r.count(&pairs, 8, "profile mirror pair count")) return false;
  profile->mirror_pairs.assign(pairs, {});
  for (auto& [left, right] : profile->mirror_pairs) {
    if (!r.string(&left, "profile mirror pair") || !r.string(&right, "profile mirror pair")) {
      return false;
    }
  }
  return r.i32(&profile->mirror_axis, "profile mirror axis") &&
         r.f64(&profile->unit_scale, "profile unit scale") &&
         r.f64(&profile->frame_rate, "profile frame rate");
}

bool read_dims(ByteReader& r, FeatureDims* dims) {
  if (!r.i32(&dims->joints, "layout joints") || !r.i32(&dims->contacts, "layout contacts") ||
      !r.i32(&dims->phase_channels, "layout phase channels") ||
      !r.i32(&dims->styles, "layout styles") ||
      !r.boolean(&dims->goal_outputs, "layout goal-outputs flag")) {
    return false;
  }
  // Bounded so that the layout's sizes cannot overflow an int; real characters are far smaller.
  constexpr int kMaxDim = 1 << 16;
  for (int d : {dims->joints, dims->contacts, dims->phase_channels, dims->styles}) {
    if (d < 0 || d > kMaxDim) return r.fail("layout dimension " + std::to_string(d));
  }
  return true;
}

bool read_dense(ByteReader& r, DenseLayer* layer, WeightPrecision precision,
                const std::string& what) {
  uint32_t rows = 0;
  uint32_t cols = 0;
  if (!r.u32(&rows, what + " rows") || !r.u32(&cols, what + " columns")) return false;
  const size_t value_bytes = precision_bytes(precision);
  const bool int8 = precision == WeightPrecision::kInt8;
  // rows * (cols weights + 1 bias, + 1 range for int8): compare without overflow before
  // allocating.
  const uint64_t per_row = static_cast<uint64_t>(cols) * value_bytes + (int8 ? 8 : 4);
  if (rows > 0 && per_row > r.remaining() / rows) {
    return r.fail(what + " is " + std::to_string(rows) + " x " + std::to_string(cols) +
                  ", more than the " + std::to_string(r.remaining()) + " bytes left can hold");
  }
  const size_t weight_bytes = static_cast<size_t>(rows) * cols * value_bytes;
  const uint8_t* p = r.take(weight_bytes, what + " weights");
  if (p == nullptr) return false;
  layer->weight.resize(rows, cols);
  if (int8) {
    // Codes, then the ranges they scale: -128 has no place in the symmetric code.
    for (size_t i = 0; i < weight_bytes; ++i) {
      if (p[i] == 0x80) {
        return r.fail(what + " weight " + std::to_string(i) + " has the int8 code -128");
      }
    }
    for (uint32_t row = 0; row < rows; ++row) {
      float range = 0.0f;
      if (!r.f32(&range, what + " row range")) return false;
      if (!(range >= 0.0f) || !std::isfinite(range)) {
        return r.fail(what + " row " + std::to_string(row) + " has the range " +
                      std::to_string(range));
      }
      for (uint32_t col = 0; col < cols; ++col) {
        const uint8_t code = p[static_cast<size_t>(row) * cols + col];
        layer->weight(row, col) = int8_value(static_cast<int8_t>(code), range);
      }
    }
  }
  size_t i = 0;
  for (uint32_t row = 0; row < rows && !int8; ++row) {
    for (uint32_t col = 0; col < cols; ++col, i += value_bytes) {
      float value = 0.0f;
      if (precision == WeightPrecision::kFloat32) {
        const uint32_t bits = static_cast<uint32_t>(p[i]) | static_cast<uint32_t>(p[i + 1]) << 8 |
                              static_cast<uint32_t>(p[i + 2]) << 16 |
                              static_cast<uint32_t>(p[i + 3]) << 24;
        value = std::bit_cast<float>(bits);
      } else {
        value = widen_weight(static_cast<uint16_t>(p[i] | p[i + 1] << 8), precision);
      }
      layer->weight(row, col) = value;
    }
  }
  layer->bias.resize(rows);
  for (uint32_t row = 0; row < rows; ++row) {
    if (!r.f32(&layer->bias[row], what + " bias")) return false;
  }
  return true;
}

bool read_weights(ByteReader& r, MoeWeights* weights, WeightPrecision precision) {
  if (!read_ints(r, &weights->gating_inputs, "gating input indices") ||
      !read_ints(r, &weights->main_inputs, "main input indices") ||
      !read_floats(r, &weights->input_mean, "input mean") ||
      !read_floats(r, &weights->input_std, "input deviation") ||
      !read_floats(r, &weights->output_mean, "output mean") ||
      !read_floats(r, &weights->output_std, "output deviation")) {
    return false;
  }
  uint32_t gating_layers = 0;
  if (!r.u32(&gating_layers, "gating layer count")) return false;
  if (gating_layers > kModelMaxLayers) {
    return r.fail("gating layer count " + std::to_string(gating_layers));
  }
  weights->gating.assign(gating_layers, DenseLayer{});
  for (uint32_t l = 0; l < gating_layers; ++l) {
    if (!read_dense(r, &weights->gating[l], precision, "gating layer " + std::to_string(l))) {
      return false;
    }
  }
  uint32_t main_layers = 0;
  if (!r.u32(&main_layers, "main layer count")) return false;
  if (main_layers > kModelMaxLayers) {
    return r.fail("main layer count " + std::to_string(main_layers));
  }
  weights->main.assign(main_layers, ExpertLayer{});
  for (uint32_t l = 0; l < main_layers; ++l) {
    uint32_t experts = 0;
    // An expert takes at least its two shape fields.
    if (!r.count(&experts, 8, "main layer " + std::to_string(l) + " expert count")) return false;
    weights->main[l].experts.assign(experts, DenseLayer{});
    for (uint32_t e = 0; e < experts; ++e) {
      const std::string what = "main layer " + std::to_string(l) + " expert " + std::to_string(e);
      if (!read_dense(r, &weights->main[l].experts[e], precision, what)) return false;
    }
  }
  return true;
}

// Version 2's output flags: bit 0 posture residual; other bits are reserved and must be 0.
bool read_output_flags(ByteReader& r, uint32_t version, RuntimeModel* model) {
  model->posture_residual = false;
  if (version < 2) return true;
  uint32_t flags = 0;
  if (!r.u32(&flags, "output flags")) return false;
  if ((flags & ~1u) != 0) return r.fail("output flags " + std::to_string(flags));
  model->posture_residual = (flags & 1u) != 0;
  return true;
}

bool read_body(ByteReader& r, uint32_t version, RuntimeModel* model) {
  return read_skeleton(r, &model->skeleton) && read_profile(r, &model->profile) &&
         read_dims(r, &model->dims) && read_output_flags(r, version, model) &&
         read_strings(r, &model->bones, "bone name") &&
         read_ints(r, &model->bone_joints, "bone joint") &&
         read_strings(r, &model->contacts, "contact name") &&
         read_strings(r, &model->style_labels, "style label") &&
         read_weights(r, &model->weights, model->precision) &&
         r.string(&model->metadata_json, "metadata");
}

// The header and trailer checks; "" when they pass.
std::string check_envelope(const uint8_t* data, size_t size, uint32_t* version_out,
                           WeightPrecision* precision) {
  if (size < kModelHeaderSize + kModelTrailerSize) {
    if (size < sizeof(kModelMagic) || std::memcmp(data, kModelMagic, sizeof(kModelMagic)) != 0) {
      return "not a model file (" + std::to_string(size) + " bytes)";
    }
    return "truncated: " + std::to_string(size) + " bytes, less than a header";
  }
  if (std::memcmp(data, kModelMagic, sizeof(kModelMagic)) != 0) {
    return "not a model file (wrong magic)";
  }
  ByteReader header(data + sizeof(kModelMagic), kModelHeaderSize - sizeof(kModelMagic));
  uint32_t version = 0;
  uint32_t code = 0;
  uint64_t declared = 0;
  header.u32(&version, "version");
  header.u32(&code, "precision");
  header.u64(&declared, "file size");
  if (version < 1 || version > kModelFormatVersion) {
    return "unsupported model format version " + std::to_string(version) +
           " (this build reads 1 to " + std::to_string(kModelFormatVersion) + ")";
  }
  *version_out = version;
  if (!precision_from_code(code, precision)) {
    return "unknown weight precision code " + std::to_string(code);
  }
  if (declared != size) {
    return (declared > size ? "truncated: " : "trailing or missing bytes: ") +
           std::to_string(size) + " bytes, the header says " + std::to_string(declared);
  }
  const size_t body = size - kModelTrailerSize;
  ByteReader trailer(data + body, kModelTrailerSize);
  uint32_t stored = 0;
  trailer.u32(&stored, "checksum");
  if (const uint32_t computed = crc32(data, body); computed != stored) {
    return "checksum mismatch (the file is corrupt)";
  }
  return "";
}

}  // namespace

bool parse_model(const uint8_t* data, size_t size, const std::string& name, RuntimeModel* model,
                 std::string* error) {
  RuntimeModel parsed;
  uint32_t version = 0;
  if (std::string e = check_envelope(data, size, &version, &parsed.precision); !e.empty()) {
    *error = name + ": " + e;
    return false;
  }
  ByteReader r(data, size - kModelTrailerSize);
  r.take(kModelHeaderSize, "header");
  if (!read_body(r, version, &parsed)) {
    *error = name + ": " + r.error();
    return false;
  }
  if (r.remaining() != 0) {
    *error = name + ": " + std::to_string(r.remaining()) + " unexpected bytes before the checksum";
    return false;
  }
  if (std::string e = validate_model(parsed); !e.empty()) {
    *error = name + ": inconsistent model: " + e;
    return false;
  }
  *model = std::move(parsed);
  return true;
}

bool read_model(const std::string& path, RuntimeModel* model, std::string* error) {
  std::vector<uint8_t> bytes;
  if (!read_whole_file(path, &bytes, error)) return false;
  return parse_model(bytes.data(), bytes.size(), path, model, error);
}

}  // namespace mib
