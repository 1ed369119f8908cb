// GLB export with tinygltf.
//
// Layout of the written file (node indices are stable, so tools and tests can rely on them):
//   nodes 0 .. J-1      the joints, in skeleton order, named after them; rest transform
//                       (translation = offset * unit_scale, no rotation: mib's rest pose has
//                       identity rotations)
//   nodes J .. J+E-1    one leaf "<joint>_end" per end site, so that viewers show the bone tips
//   node  J+E           "<stem>_bones": a bone-stick mesh bound to the skin, if the skeleton has
//                       any bone of non-zero length (a skin alone draws nothing in most viewers)
//   skin 0              all joints, inverse bind matrices of the rest pose, skeleton = node 0
//   animation 0         named after the file stem; per joint a rotation channel and, for the root
//                       and every joint whose translation is animated, a translation channel; all
//                       LINEAR samplers share one time accessor (frame * frame_time seconds)
// The scene's roots are the root joint and the mesh node: glTF ignores a skinned mesh node's own
// transform, and validators warn when such a node is not a root.
//
// Everything goes into one binary buffer; each buffer view starts on a 4-byte boundary and holds
// exactly one accessor, so no byteStride is needed.
//
// tinygltf comes from Debian's libtinygltf-dev, which builds the implementation into a shared
// library: this file includes the declarations only and must not define TINYGLTF_IMPLEMENTATION
// (nor the TINYGLTF_NO_STB_* macros, which would change what the header declares).
#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "mib/offline/error.h"
#include "mib/offline/file_util.h"
#include "mib/offline/glb.h"

namespace mib {
namespace {

constexpr int kArrayBuffer = 34962;         // GL ARRAY_BUFFER: vertex attributes
constexpr int kElementArrayBuffer = 34963;  // GL ELEMENT_ARRAY_BUFFER: indices

// Appends typed arrays to the model's single buffer, one buffer view and accessor each.
class BufferBuilder {
 public:
  explicit BufferBuilder(tinygltf::Model* model) : model_(model) {}

  // `data` holds `count` elements of `components` values of `component_type` each.
  int add_accessor(const void* data, size_t bytes, int component_type, int type, size_t count,
                   int target) {
    std::vector<unsigned char>& buffer = model_->buffers[0].data;
    const size_t offset = buffer.size();  // always a multiple of 4, see below
    buffer.resize(offset + bytes);
    std::memcpy(buffer.data() + offset, data, bytes);
    buffer.resize((buffer.size() + 3) / 4 * 4, 0);

    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = offset;
    view.byteLength = bytes;
    view.target = target;
    model_->bufferViews.push_back(view);

    tinygltf::Accessor accessor;
    accessor.bufferView = static_cast<int>(model_->bufferViews.size()) - 1;
    accessor.byteOffset = 0;
    accessor.componentType = component_type;
    accessor.type = type;
    accessor.count = count;
    model_->accessors.push_back(accessor);
    return static_cast<int>(model_->accessors.size()) - 1;
  }

  int add_floats(const std::vector<float>& values, int type, int components, int target,
                 bool with_bounds) {
    const size_t count = values.size() / static_cast<size_t>(components);
    const int index = add_accessor(values.data(), values.size() * sizeof(float),
                                   TINYGLTF_COMPONENT_TYPE_FLOAT, type, count, target);
    if (with_bounds && count > 0) {
      tinygltf::Accessor& accessor = model_->accessors[index];
      accessor.minValues.assign(static_cast<size_t>(components),
                                std::numeric_limits<double>::infinity());
      accessor.maxValues.assign(static_cast<size_t>(components),
                                -std::numeric_limits<double>::infinity());
      for (size_t i = 0; i < values.size(); ++i) {
        const size_t c = i % static_cast<size_t>(components);
        accessor.minValues[c] = std::min(accessor.minValues[c], static_cast<double>(values[i]));
        accessor.maxValues[c] = std::max(accessor.maxValues[c], static_cast<double>(values[i]));
      }
    }
    return index;
  }

 private:
  tinygltf::Model* model_;
};

// Narrows to float, refusing values that float cannot hold (they would become inf in the file).
float to_float(double value, const std::string& path) {
  const auto narrowed = static_cast<float>(value);
  if (!std::isfinite(narrowed)) {
    throw Error(path + ": value " + std::to_string(value) + " does not fit a glTF float");
  }
  return narrowed;
}

// A joint's translation needs a channel if it is the root, the file animated it, or it moves away
// from the rest offset in any frame (clips imported from other formats carry no channel layout).
bool translation_is_animated(const Clip& clip, int joint) {
  if (joint == 0 || clip.skeleton.has_translation_channels(joint)) return true;
  const Vec3& offset = clip.skeleton.joint(joint).offset;
  const double tolerance = 1e-9 * std::max(1.0, offset.norm());
  for (const Pose& pose : clip.frames) {
    if ((pose.translations[joint] - offset).norm() > tolerance) return true;
  }
  return false;
}

// A bone stick: an octahedron from `base` to `tip` (Blender's bone shape), bound to one joint.
struct StickMesh {
  std::vector<float> positions;
  std::vector<uint16_t> joints;
  std::vector<float> weights;
  std::vector<uint32_t> indices;
};

void add_stick(const Vec3& base, const Vec3& tip, int joint, StickMesh* mesh) {
  const Vec3 axis = tip - base;
  const double length = axis.norm();
  const Vec3 direction = axis / length;
  // Any unit vector perpendicular to the bone, then a second one to complete the frame.
  const Vec3 helper = std::abs(direction.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 u = direction.cross(helper).normalized();
  const Vec3 v = direction.cross(u);
  const double width = 0.1 * length;
  const Vec3 ring_centre = base + 0.15 * axis;
  const std::array<Vec3, 6> corners = {base,
                                       tip,
                                       ring_centre + width * u,
                                       ring_centre + width * v,
                                       ring_centre - width * u,
                                       ring_centre - width * v};
  const auto first = static_cast<uint32_t>(mesh->positions.size() / 3);
  for (const Vec3& corner : corners) {
    for (int c = 0; c < 3; ++c) mesh->positions.push_back(static_cast<float>(corner[c]));
    mesh->joints.insert(mesh->joints.end(), {static_cast<uint16_t>(joint), 0, 0, 0});
    mesh->weights.insert(mesh->weights.end(), {1.0f, 0.0f, 0.0f, 0.0f});
  }
  for (uint32_t r = 0; r < 4; ++r) {
    const uint32_t a = 2 + r;
    const uint32_t b = 2 + (r + 1) % 4;
    for (const uint32_t apex : {0u, 1u}) {
      std::array<uint32_t, 3> triangle = {apex, a, b};
      // Counter-clockwise seen from outside (glTF front faces): flip if the normal points inwards.
      const Vec3 normal = (corners[triangle[1]] - corners[triangle[0]])
                              .cross(corners[triangle[2]] - corners[triangle[0]]);
      const Vec3 outwards = (corners[a] + corners[b]) * 0.5 - ring_centre;
      if (normal.dot(outwards) < 0) std::swap(triangle[1], triangle[2]);
      for (const uint32_t corner : triangle) mesh->indices.push_back(first + corner);
    }
  }
}

// `rest_positions` and `end_positions` are world positions in the rest pose, already scaled.
void add_skin_and_mesh(const Skeleton& skeleton, const std::vector<Vec3>& rest_positions,
                       const std::vector<std::optional<Vec3>>& end_positions,
                       const std::string& stem, BufferBuilder* buffers, tinygltf::Model* model) {
  const int num_joints = skeleton.num_joints();
  if (num_joints > std::numeric_limits<uint16_t>::max()) return;  // JOINTS_0 is 16-bit here

  // Sticks from each joint to its children and to its end site; zero-length bones (a root at the
  // hips' position, say) are skipped. Vertices are in bind (rest) space.
  StickMesh mesh;
  double extent = 0.0;
  for (const Vec3& p : rest_positions) extent = std::max(extent, p.norm());
  const double min_length = 1e-6 * std::max(extent, 1e-6);
  for (int j = 0; j < num_joints; ++j) {
    std::vector<Vec3> tips;
    for (const int child : skeleton.children(j)) {
      tips.push_back(rest_positions[child]);
    }
    if (end_positions[j]) tips.push_back(*end_positions[j]);
    for (const Vec3& tip : tips) {
      if ((tip - rest_positions[j]).norm() > min_length) {
        add_stick(rest_positions[j], tip, j, &mesh);
      }
    }
  }
  if (mesh.indices.empty()) return;  // nothing to draw: write the skeleton alone

  // Inverse bind matrices: the rest pose has identity rotations, so each is a translation by
  // -rest position (column-major 4x4).
  std::vector<float> inverse_bind;
  inverse_bind.reserve(num_joints * 16);
  for (const Vec3& p : rest_positions) {
    Eigen::Matrix4f matrix = Eigen::Matrix4f::Identity();  // column-major, as glTF wants
    matrix.block<3, 1>(0, 3) = -p.cast<float>();
    inverse_bind.insert(inverse_bind.end(), matrix.data(), matrix.data() + 16);
  }
  tinygltf::Skin skin;
  skin.name = stem;
  skin.skeleton = 0;
  skin.inverseBindMatrices =
      buffers->add_floats(inverse_bind, TINYGLTF_TYPE_MAT4, 16, 0, /*with_bounds=*/false);
  for (int j = 0; j < num_joints; ++j) skin.joints.push_back(j);
  model->skins.push_back(skin);

  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.attributes["POSITION"] =
      buffers->add_floats(mesh.positions, TINYGLTF_TYPE_VEC3, 3, kArrayBuffer, true);
  primitive.attributes["JOINTS_0"] =
      buffers->add_accessor(mesh.joints.data(), mesh.joints.size() * sizeof(uint16_t),
                            TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4,
                            mesh.joints.size() / 4, kArrayBuffer);
  primitive.attributes["WEIGHTS_0"] =
      buffers->add_floats(mesh.weights, TINYGLTF_TYPE_VEC4, 4, kArrayBuffer, false);
  if (mesh.positions.size() / 3 <= std::numeric_limits<uint16_t>::max()) {
    std::vector<uint16_t> short_indices(mesh.indices.begin(), mesh.indices.end());
    primitive.indices =
        buffers->add_accessor(short_indices.data(), short_indices.size() * sizeof(uint16_t),
                              TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR,
                              short_indices.size(), kElementArrayBuffer);
  } else {
    primitive.indices =
        buffers->add_accessor(mesh.indices.data(), mesh.indices.size() * sizeof(uint32_t),
                              TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                              mesh.indices.size(), kElementArrayBuffer);
  }
  tinygltf::Mesh gltf_mesh;
  gltf_mesh.name = stem + "_bones";
  gltf_mesh.primitives.push_back(primitive);
  model->meshes.push_back(gltf_mesh);

  tinygltf::Node node;
  node.name = stem + "_bones";
  node.mesh = 0;
  node.skin = 0;
  model->nodes.push_back(node);
  model->scenes[0].nodes.push_back(static_cast<int>(model->nodes.size()) - 1);
}

void add_animation(const Clip& clip, double unit_scale, const std::string& stem,
                   const std::string& path, BufferBuilder* buffers, tinygltf::Model* model) {
  const int num_frames = clip.num_frames();
  if (num_frames == 0) return;  // a skeleton without motion: no animation at all

  std::vector<float> times(num_frames);
  for (int f = 0; f < num_frames; ++f) {
    times[f] = to_float(f * clip.frame_time, path);
    // glTF requires strictly increasing key times; float runs out of resolution only for
    // absurdly long clips, but then the file would be silently wrong.
    if (f > 0 && !(times[f] > times[f - 1])) {
      throw Error(path + ": clip too long for glTF float key times at this frame rate");
    }
  }
  const int time_accessor = buffers->add_floats(times, TINYGLTF_TYPE_SCALAR, 1, 0, true);

  tinygltf::Animation animation;
  animation.name = stem;
  auto add_channel = [&](int node, const char* target_path, int output) {
    tinygltf::AnimationSampler sampler;
    sampler.input = time_accessor;
    sampler.output = output;
    sampler.interpolation = "LINEAR";
    animation.samplers.push_back(sampler);
    tinygltf::AnimationChannel channel;
    channel.sampler = static_cast<int>(animation.samplers.size()) - 1;
    channel.target_node = node;
    channel.target_path = target_path;
    animation.channels.push_back(channel);
  };

  for (int j = 0; j < clip.skeleton.num_joints(); ++j) {
    const auto joint = static_cast<size_t>(j);
    // glTF slerps between keys but need not take the shorter arc, so keep consecutive keys in the
    // same hemisphere; quaternions are (x, y, z, w) in glTF.
    std::vector<float> rotations;
    rotations.reserve(num_frames * 4);
    Quat previous = Quat::Identity();
    for (int f = 0; f < num_frames; ++f) {
      Quat q = clip.frames[f].rotations[joint].normalized();
      if (f > 0 && q.dot(previous) < 0) q.coeffs() = -q.coeffs();
      previous = q;
      rotations.insert(rotations.end(), {static_cast<float>(q.x()), static_cast<float>(q.y()),
                                         static_cast<float>(q.z()), static_cast<float>(q.w())});
    }
    add_channel(j, "rotation", buffers->add_floats(rotations, TINYGLTF_TYPE_VEC4, 4, 0, false));

    if (translation_is_animated(clip, j)) {
      std::vector<float> translations;
      translations.reserve(num_frames * 3);
      for (const Pose& pose : clip.frames) {
        for (int c = 0; c < 3; ++c) {
          translations.push_back(to_float(pose.translations[joint][c] * unit_scale, path));
        }
      }
      add_channel(j, "translation",
                  buffers->add_floats(translations, TINYGLTF_TYPE_VEC3, 3, 0, true));
    }
  }
  model->animations.push_back(animation);
}

}  // namespace

std::string format_glb(const Clip& clip, const std::string& name, const GlbWriteOptions& options) {
  if (!(options.unit_scale > 0) || !std::isfinite(options.unit_scale)) {
    throw Error(name + ": GLB unit scale must be a positive number, got " +
                std::to_string(options.unit_scale));
  }
  if (const std::string problem = clip.validate(); !problem.empty()) {
    throw Error(name + ": cannot write an invalid clip: " + problem);
  }
  const Skeleton& skeleton = clip.skeleton;
  const int num_joints = skeleton.num_joints();
  std::string stem = std::filesystem::path(name).stem().string();
  if (stem.empty()) stem = "mib";

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "mib";
  model.buffers.emplace_back();
  model.scenes.emplace_back();
  model.scenes[0].name = stem;
  model.defaultScene = 0;

  // Joint nodes first (node index == joint index), then the end-site leaves.
  std::vector<Vec3> rest_positions(num_joints);
  for (int j = 0; j < num_joints; ++j) {
    const Joint& joint = skeleton.joint(j);
    const Vec3 offset = joint.offset * options.unit_scale;
    rest_positions[j] = joint.parent < 0 ? offset : rest_positions[joint.parent] + offset;
    tinygltf::Node node;
    node.name = joint.name;
    if (!offset.isZero(0.0)) {
      node.translation = {offset.x(), offset.y(), offset.z()};
    }
    model.nodes.push_back(node);
    if (joint.parent >= 0) model.nodes[joint.parent].children.push_back(j);
  }
  // End sites: leaf nodes after all joints.
  std::vector<std::optional<Vec3>> end_positions(num_joints);
  for (int j = 0; j < num_joints; ++j) {
    const Joint& joint = skeleton.joint(j);
    if (!joint.end_site) continue;
    const Vec3 offset = *joint.end_site * options.unit_scale;
    end_positions[j] = rest_positions[j] + offset;
    tinygltf::Node node;
    node.name = joint.name + "_end";
    node.translation = {offset.x(), offset.y(), offset.z()};
    model.nodes.push_back(node);
    model.nodes[j].children.push_back(static_cast<int>(model.nodes.size()) - 1);
  }
  model.scenes[0].nodes.push_back(0);

  BufferBuilder buffers(&model);
  add_skin_and_mesh(skeleton, rest_positions, end_positions, stem, &buffers, &model);
  add_animation(clip, options.unit_scale, stem, name, &buffers, &model);
  model.buffers[0].data.resize((model.buffers[0].data.size() + 3) / 4 * 4, 0);

  tinygltf::TinyGLTF writer;
  std::ostringstream stream;
  if (!writer.WriteGltfSceneToStream(&model, stream, /*prettyPrint=*/false,
                                     /*writeBinary=*/true)) {
    throw Error(name + ": cannot encode the GLB");
  }
  return stream.str();
}

void write_glb(const Clip& clip, const std::string& path, const GlbWriteOptions& options) {
  write_file_atomically(path, format_glb(clip, path, options));
}

}  // namespace mib
