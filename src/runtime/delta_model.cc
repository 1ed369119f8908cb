#include "mib/runtime/delta_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "byte_buffer.h"
#include "mib/core/crc32.h"
#include "weight_precision.h"
#include "whole_file.h"

namespace mib {
namespace {

constexpr char kDeltaMagic[8] = {'M', 'I', 'B', 'D', 'E', 'L', 'T', 'A'};
// Version 2 added the input flags after the length unit; version 3 the weight encoding (the
// phase-gated format's precision codes: 0 float32, 1 float16, 2 bfloat16, 3 int8) and the network
// count after them. Versions 1 and 2 (one float32 network) still load.
constexpr uint32_t kDeltaFormatVersion = 3;
constexpr int32_t kGlobalPositionsFlag = 1;
constexpr uint32_t kMaxNetworks = 16;
constexpr size_t kDeltaHeaderSize = 8 + 4 + 8;  // magic, version, file size
constexpr size_t kDeltaTrailerSize = 4;         // CRC-32 of everything before it
constexpr uint32_t kMaxLayers = 64;

bool all_finite(const Eigen::MatrixXf& m) { return m.allFinite(); }

// How layer `index` of a network is stored for the model's weight precision. With int8 the first
// layer stays float16: it reads the raw inputs with the difference inputs' normalisation folded
// in (train/delta_trainer.h), so a row's weights on consecutive context poses are large and of
// opposite sign, and rounding them to int8 leaves errors that no longer cancel (RESULTS.md
// section 0o: L2P 1.92 against 1.12 at 30 frames with it int8, 1.1175 with the others int8).
WeightPrecision layer_precision(WeightPrecision model_precision, size_t index) {
  return model_precision == WeightPrecision::kInt8 && index == 0 ? WeightPrecision::kFloat16
                                                                 : model_precision;
}

void write_vector(ByteWriter& w, const Eigen::VectorXf& v) {
  w.u32(static_cast<uint32_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) w.f32(v[i]);
}

bool read_vector(ByteReader& r, Eigen::VectorXf* v, const std::string& what) {
  uint32_t n = 0;
  if (!r.count(&n, 4, what + " size")) return false;
  v->resize(n);
  for (uint32_t i = 0; i < n; ++i) {
    if (!r.f32(&(*v)[i], what)) return false;
  }
  return true;
}

bool read_int(ByteReader& r, int* value, const char* what) {
  int32_t v = 0;
  if (!r.i32(&v, what)) return false;
  *value = v;
  return true;
}

}  // namespace

namespace {

std::string validate_network(const DeltaWindowShape& shape, const DeltaNetwork& network) {
  if (network.input_mean.size() != shape.input_size() ||
      network.input_std.size() != shape.input_size()) {
    return "input normalisation is not " + std::to_string(shape.input_size()) + " long";
  }
  if (!all_finite(network.input_mean) || !all_finite(network.input_std) ||
      !(network.input_std.array() > 0.0f).all()) {
    return "input normalisation not finite and positive";
  }
  if (network.layers.empty()) return "no layers";
  Eigen::Index width = shape.input_size();
  for (size_t l = 0; l < network.layers.size(); ++l) {
    const DenseLayer& layer = network.layers[l];
    if (layer.weight.cols() != width || layer.bias.size() != layer.weight.rows() ||
        layer.weight.rows() < 1) {
      return "layer " + std::to_string(l) + " has the wrong shape";
    }
    if (!all_finite(layer.weight) || !all_finite(layer.bias)) {
      return "layer " + std::to_string(l) + " has non-finite weights";
    }
    width = layer.weight.rows();
  }
  if (width != shape.output_size()) {
    return "the last layer gives " + std::to_string(width) + " outputs, the window needs " +
           std::to_string(shape.output_size());
  }
  if (network.output_scale.size() != width || !all_finite(network.output_scale)) {
    return "output scale is not " + std::to_string(width) + " finite numbers";
  }
  return {};
}

}  // namespace

std::string validate_delta_model(const DeltaModel& model) {
  const DeltaWindowShape& shape = model.shape;
  if (std::string e = shape.validate(); !e.empty()) return e;
  if (static_cast<int>(model.joint_names.size()) != shape.num_joints ||
      model.parents.size() != model.joint_names.size()) {
    return "joint list does not match the joint count";
  }
  for (size_t j = 0; j < model.parents.size(); ++j) {
    const int parent = model.parents[j];
    if (j == 0 ? parent != -1 : (parent < 0 || parent >= static_cast<int>(j))) {
      return "joint " + std::to_string(j) + " has parent " + std::to_string(parent);
    }
  }
  if (model.networks.empty() || model.networks.size() > kMaxNetworks) {
    return std::to_string(model.networks.size()) + " networks (1 to " +
           std::to_string(kMaxNetworks) + " expected)";
  }
  for (size_t n = 0; n < model.networks.size(); ++n) {
    std::string e = validate_network(shape, model.networks[n]);
    const std::vector<DenseLayer>& layers = model.networks[n].layers;
    for (size_t l = 0; e.empty() && l < layers.size(); ++l) {
      if (layer_precision(model.weight_precision, l) == WeightPrecision::kFloat16 &&
          layers[l].weight.cwiseAbs().maxCoeff() > 65504.0f) {
        e = "layer " + std::to_string(l) +
            ": weights beyond float16's range (store them as float32)";
      }
    }
    if (!e.empty())
      return model.networks.size() == 1 ? e : "network " + std::to_string(n) + ": " + e;
  }
  return {};
}

bool combine_delta_models(const std::vector<DeltaModel>& members, DeltaModel* out,
                          std::string* error) {
  if (members.empty()) {
    *error = "no models to combine";
    return false;
  }
  const DeltaModel& first = members.front();
  DeltaModel combined;
  combined.shape = first.shape;
  combined.joint_names = first.joint_names;
  combined.parents = first.parents;
  combined.weight_precision = first.weight_precision;
  std::string metadata = "{\"ensemble\":[";
  for (size_t m = 0; m < members.size(); ++m) {
    const DeltaModel& member = members[m];
    const DeltaWindowShape& a = member.shape;
    const DeltaWindowShape& b = first.shape;
    if (a.num_joints != b.num_joints || a.context_frames != b.context_frames ||
        a.control_points != b.control_points || a.min_length != b.min_length ||
        a.max_length != b.max_length ||
        std::abs(a.length_unit - b.length_unit) > 1e-6 * b.length_unit ||
        a.global_positions != b.global_positions) {
      *error = "model " + std::to_string(m + 1) +
               " reads or writes other windows than model 1 (context, control points, gap "
               "lengths, length unit or input flags differ)";
      return false;
    }
    if (member.joint_names != first.joint_names || member.parents != first.parents) {
      *error = "model " + std::to_string(m + 1) + " has another skeleton than model 1";
      return false;
    }
    combined.networks.insert(combined.networks.end(), member.networks.begin(),
                             member.networks.end());
    if (member.weight_precision != first.weight_precision)
      combined.weight_precision = WeightPrecision::kFloat32;
    metadata += (m > 0 ? "," : "") + (member.metadata_json.empty() ? "null" : member.metadata_json);
  }
  combined.metadata_json = metadata + "]}";
  if (std::string e = validate_delta_model(combined); !e.empty()) {
    *error = "the ensemble is inconsistent: " + e;
    return false;
  }
  *out = std::move(combined);
  return true;
}

void round_delta_weights(WeightPrecision precision, DeltaModel* model) {
  model->weight_precision = precision;
  for (DeltaNetwork& network : model->networks) {
    for (size_t l = 0; l < network.layers.size(); ++l)
      round_matrix(layer_precision(precision, l), &network.layers[l].weight);
  }
}

std::vector<uint8_t> serialize_delta_model(const DeltaModel& model) {
  ByteWriter w;
  for (char c : kDeltaMagic) w.u8(static_cast<uint8_t>(c));
  w.u32(kDeltaFormatVersion);
  w.u64(0);  // the file size, patched below
  const DeltaWindowShape& shape = model.shape;
  w.i32(shape.num_joints);
  w.i32(shape.context_frames);
  w.i32(shape.control_points);
  w.i32(shape.min_length);
  w.i32(shape.max_length);
  w.f64(shape.length_unit);
  w.i32(shape.global_positions ? kGlobalPositionsFlag : 0);
  w.i32(static_cast<int32_t>(precision_code(model.weight_precision)));
  w.u32(static_cast<uint32_t>(model.networks.size()));
  for (size_t j = 0; j < model.joint_names.size(); ++j) {
    w.string(model.joint_names[j]);
    w.i32(model.parents[j]);
  }
  for (const DeltaNetwork& network : model.networks) {
    write_vector(w, network.input_mean);
    write_vector(w, network.input_std);
    w.u32(static_cast<uint32_t>(network.layers.size()));
    for (size_t l = 0; l < network.layers.size(); ++l) {
      const DenseLayer& layer = network.layers[l];
      const WeightPrecision precision = layer_precision(model.weight_precision, l);
      w.u32(static_cast<uint32_t>(layer.weight.rows()));
      w.u32(static_cast<uint32_t>(layer.weight.cols()));
      // int8: the codes row after row, then each row's range (as the phase-gated format).
      std::vector<float> ranges;
      for (Eigen::Index r = 0; r < layer.weight.rows(); ++r) {
        const float range =
            precision == WeightPrecision::kInt8 ? int8_row_range(layer.weight.row(r)) : 0.0f;
        if (precision == WeightPrecision::kInt8) ranges.push_back(range);
        for (Eigen::Index c = 0; c < layer.weight.cols(); ++c) {
          const float value = layer.weight(r, c);
          if (precision == WeightPrecision::kFloat32) {
            w.f32(value);
          } else if (precision == WeightPrecision::kInt8) {
            w.u8(static_cast<uint8_t>(int8_code(value, range)));
          } else {
            w.u16(narrow_weight(value, precision));
          }
        }
      }
      for (const float range : ranges) w.f32(range);
      write_vector(w, layer.bias);
    }
    write_vector(w, network.output_scale);
  }
  w.string(model.metadata_json);
  w.patch_u64(8 + 4, w.size() + kDeltaTrailerSize);
  w.u32(crc32(w.bytes().data(), w.size()));
  return w.bytes();
}

bool parse_delta_model(const uint8_t* data, size_t size, const std::string& name, DeltaModel* model,
                       std::string* error) {
  auto fail = [&](const std::string& what) {
    *error = name + ": " + what;
    return false;
  };
  if (size < kDeltaHeaderSize + kDeltaTrailerSize ||
      !std::equal(kDeltaMagic, kDeltaMagic + 8, data)) {
    return fail("not a mib residual interpolation model (no MIBDELTA header)");
  }
  ByteReader header(data + 8, kDeltaHeaderSize - 8);
  uint32_t version = 0;
  uint64_t declared = 0;
  header.u32(&version, "version");
  header.u64(&declared, "file size");
  if (version < 1 || version > kDeltaFormatVersion) {
    return fail("unsupported format version " + std::to_string(version) + " (this build reads " +
                std::to_string(kDeltaFormatVersion) + ")");
  }
  if (declared != size) {
    return fail(std::string(declared > size ? "truncated: " : "trailing or missing bytes: ") +
                std::to_string(size) + " bytes, the header says " + std::to_string(declared));
  }
  const size_t body = size - kDeltaTrailerSize;
  ByteReader trailer(data + body, kDeltaTrailerSize);
  uint32_t stored = 0;
  trailer.u32(&stored, "checksum");
  if (crc32(data, body) != stored) return fail("checksum mismatch (the file is corrupt)");

  DeltaModel parsed;
  ByteReader r(data + kDeltaHeaderSize, body - kDeltaHeaderSize);
  DeltaWindowShape& shape = parsed.shape;
  read_int(r, &shape.num_joints, "joint count");
  read_int(r, &shape.context_frames, "context frames");
  read_int(r, &shape.control_points, "control points");
  read_int(r, &shape.min_length, "shortest gap");
  read_int(r, &shape.max_length, "longest gap");
  r.f64(&shape.length_unit, "length unit");
  if (version >= 2) {
    int flags = 0;
    if (!read_int(r, &flags, "input flags")) return fail(r.error());
    if ((flags & ~kGlobalPositionsFlag) != 0)
      return fail("unknown input flags " + std::to_string(flags));
    shape.global_positions = (flags & kGlobalPositionsFlag) != 0;
  }
  uint32_t networks = 1;
  if (version >= 3) {
    int encoding = 0;
    if (!read_int(r, &encoding, "weight encoding") || !r.u32(&networks, "network count")) {
      return fail(r.error());
    }
    if (encoding < 0 ||
        !precision_from_code(static_cast<uint32_t>(encoding), &parsed.weight_precision)) {
      return fail("unknown weight encoding " + std::to_string(encoding));
    }
    if (networks < 1 || networks > kMaxNetworks) {
      return fail("network count " + std::to_string(networks) + " is not 1 to " +
                  std::to_string(kMaxNetworks));
    }
  }
  if (!r.ok()) return fail(r.error());
  if (std::string e = shape.validate(); !e.empty()) return fail("inconsistent model: " + e);
  for (int j = 0; j < shape.num_joints; ++j) {
    std::string joint_name;
    int parent = 0;
    if (!r.string(&joint_name, "joint name") || !read_int(r, &parent, "joint parent")) {
      return fail(r.error());
    }
    parsed.joint_names.push_back(std::move(joint_name));
    parsed.parents.push_back(parent);
  }
  for (uint32_t n = 0; n < networks; ++n) {
    DeltaNetwork network;
    if (!read_vector(r, &network.input_mean, "input mean") ||
        !read_vector(r, &network.input_std, "input deviation")) {
      return fail(r.error());
    }
    uint32_t layers = 0;
    if (!r.u32(&layers, "layer count")) return fail(r.error());
    if (layers < 1 || layers > kMaxLayers) {
      return fail("layer count " + std::to_string(layers) + " is not 1 to " +
                  std::to_string(kMaxLayers));
    }
    for (uint32_t l = 0; l < layers; ++l) {
      const WeightPrecision precision = layer_precision(parsed.weight_precision, l);
      const bool int8 = precision == WeightPrecision::kInt8;
      const uint64_t weight_bytes = precision_bytes(precision);
      uint32_t rows = 0, cols = 0;
      if (!r.u32(&rows, "layer rows") || !r.u32(&cols, "layer columns")) return fail(r.error());
      // Each row: its weights, and with int8 its range.
      const uint64_t row_bytes = static_cast<uint64_t>(cols) * weight_bytes + (int8 ? 4 : 0);
      if (rows == 0 || cols == 0 || rows > r.remaining() / row_bytes) {
        return fail("layer " + std::to_string(l) + " of " + std::to_string(rows) + " x " +
                    std::to_string(cols) + " weights does not fit the file");
      }
      DenseLayer layer;
      layer.weight.resize(rows, cols);
      for (uint32_t i = 0; i < rows && r.ok(); ++i) {
        for (uint32_t c = 0; c < cols; ++c) {
          if (precision == WeightPrecision::kFloat32) {
            r.f32(&layer.weight(i, c), "weight");
          } else if (int8) {
            uint8_t code = 0;
            r.u8(&code, "weight");
            // -128 has no place in the symmetric code.
            if (code == 0x80) return fail("layer " + std::to_string(l) + " has the int8 code -128");
            layer.weight(i, c) = static_cast<float>(static_cast<int8_t>(code));
          } else {
            uint16_t bits = 0;
            r.u16(&bits, "weight");
            layer.weight(i, c) = widen_weight(bits, precision);
          }
        }
      }
      for (uint32_t i = 0; int8 && i < rows && r.ok(); ++i) {
        float range = 0.0f;
        r.f32(&range, "row range");
        if (r.ok() && (!(range >= 0.0f) || !std::isfinite(range))) {
          return fail("layer " + std::to_string(l) + " row " + std::to_string(i) +
                      " has the range " + std::to_string(range));
        }
        for (uint32_t c = 0; c < cols; ++c) {
          layer.weight(i, c) = int8_value(static_cast<int8_t>(layer.weight(i, c)), range);
        }
      }
      if (!read_vector(r, &layer.bias, "bias")) return fail(r.error());
      network.layers.push_back(std::move(layer));
    }
    if (!read_vector(r, &network.output_scale, "output scale")) return fail(r.error());
    parsed.networks.push_back(std::move(network));
  }
  if (!r.string(&parsed.metadata_json, "metadata")) return fail(r.error());
  if (r.remaining() != 0) {
    return fail(std::to_string(r.remaining()) + " unexpected bytes before the checksum");
  }
  if (std::string e = validate_delta_model(parsed); !e.empty()) {
    return fail("inconsistent model: " + e);
  }
  *model = std::move(parsed);
  return true;
}

bool read_delta_model(const std::string& path, DeltaModel* model, std::string* error) {
  std::vector<uint8_t> bytes;
  if (!read_whole_file(path, &bytes, error)) return false;
  return parse_delta_model(bytes.data(), bytes.size(), path, model, error);
}

bool write_delta_model(const std::string& path, const DeltaModel& model, std::string* error) {
  if (std::string problem = validate_delta_model(model); !problem.empty()) {
    *error = path + ": not writing an inconsistent model: " + problem;
    return false;
  }
  return write_file_through_partial(path, serialize_delta_model(model), error);
}

std::string delta_skeleton_mismatch(const DeltaModel& model, const Skeleton& skeleton) {
  if (skeleton.num_joints() != model.shape.num_joints) {
    return "the skeleton has " + std::to_string(skeleton.num_joints()) +
           " joints, the model was trained on " + std::to_string(model.shape.num_joints);
  }
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    const Joint& joint = skeleton.joint(j);
    if (joint.name != model.joint_names[static_cast<size_t>(j)] ||
        joint.parent != model.parents[static_cast<size_t>(j)]) {
      return "joint " + std::to_string(j) + " is " + joint.name + " (parent " +
             std::to_string(joint.parent) + "), the model's is " +
             model.joint_names[static_cast<size_t>(j)] + " (parent " +
             std::to_string(model.parents[static_cast<size_t>(j)]) + ")";
    }
  }
  return {};
}

DeltaInterpolator::DeltaInterpolator(DeltaModel model) : model_(std::move(model)) {
  if (std::string e = validate_delta_model(model_); !e.empty()) {
    throw std::invalid_argument("inconsistent residual interpolation model: " + e);
  }
}

std::string DeltaInterpolator::check(const DeltaRequest& request) const {
  const DeltaWindowShape& shape = model_.shape;
  if (request.target == nullptr) return "no key after the gap";
  if (static_cast<int>(request.context.size()) < shape.context_frames) {
    return "the model reads " + std::to_string(shape.context_frames) +
           " poses before the gap, the request has " + std::to_string(request.context.size());
  }
  if (request.length < shape.min_length || request.length > shape.max_length) {
    return "a gap of " + std::to_string(request.length) + " frames; the model was trained on " +
           std::to_string(shape.min_length) + " to " + std::to_string(shape.max_length);
  }
  auto wrong = [&](const Pose& pose) {
    return pose.num_joints() != shape.num_joints ||
           static_cast<int>(pose.translations.size()) != shape.num_joints;
  };
  if (wrong(*request.target)) return "the key does not have the model's joint count";
  for (const Pose& pose : request.context) {
    if (wrong(pose)) return "a context pose does not have the model's joint count";
  }
  return {};
}

std::vector<std::vector<Pose>> DeltaInterpolator::in_between(
    std::span<const DeltaRequest> requests) const {
  const DeltaWindowShape& shape = model_.shape;
  for (const DeltaRequest& request : requests) {
    if (std::string e = check(request); !e.empty()) throw std::invalid_argument(e);
  }
  const Eigen::Index batch = static_cast<Eigen::Index>(requests.size());
  Eigen::MatrixXd input(shape.input_size(), batch);
  for (Eigen::Index b = 0; b < batch; ++b) {
    const DeltaRequest& request = requests[static_cast<size_t>(b)];
    encode_window(shape, model_.parents, request.context, *request.target, request.length,
                  input.col(b).data());
  }
  const Eigen::MatrixXf raw = input.cast<float>();
  Eigen::MatrixXf correction = Eigen::MatrixXf::Zero(shape.output_size(), batch);
  for (const DeltaNetwork& network : model_.networks) {
    Eigen::MatrixXf x =
        ((raw.colwise() - network.input_mean).array().colwise() / network.input_std.array())
            .matrix();
    for (size_t l = 0; l < network.layers.size(); ++l) {
      const DenseLayer& layer = network.layers[l];
      Eigen::MatrixXf y = layer.weight * x;
      y.colwise() += layer.bias;
      if (l + 1 < network.layers.size()) {
        y = y.array().unaryExpr([](float v) { return v > 0.0f ? v : std::expm1(v); }).matrix();
      }
      x = std::move(y);
    }
    correction += (x.array().colwise() * network.output_scale.array()).matrix();
  }
  correction /= static_cast<float>(model_.networks.size());
  std::vector<std::vector<Pose>> out;
  out.reserve(requests.size());
  for (Eigen::Index b = 0; b < batch; ++b) {
    const DeltaRequest& request = requests[static_cast<size_t>(b)];
    out.push_back(decode_window(shape, request.context.back(), *request.target, request.length,
                                correction.col(b).data()));
  }
  return out;
}

}  // namespace mib
