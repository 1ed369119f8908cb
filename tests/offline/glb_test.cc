// GLB export: the file's structure read back with tinygltf, and its motion read back with the
// assimp importer (which also tests import_scene on a known file).
#include "mib/offline/glb.h"

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "mib/core/clip_ops.h"
#include "mib/offline/bvh.h"
#include "mib/offline/error.h"
#include "mib/offline/scene_import.h"
#include "offline/scene_test_support.h"
#include "test_support.h"

namespace mib {
namespace {

tinygltf::Model load_glb(const std::string& path) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string error, warning;
  const bool ok = loader.LoadBinaryFromFile(&model, &error, &warning, path);
  EXPECT_TRUE(ok) << error;
  EXPECT_EQ(warning, "");
  return model;
}

// The float values of an accessor, component by component.
std::vector<float> read_floats(const tinygltf::Model& model, int accessor_index) {
  const tinygltf::Accessor& accessor = model.accessors.at(accessor_index);
  EXPECT_EQ(accessor.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  const tinygltf::BufferView& view = model.bufferViews.at(accessor.bufferView);
  const int components = tinygltf::GetNumComponentsInType(accessor.type);
  std::vector<float> values(accessor.count * components);
  EXPECT_LE(accessor.byteOffset + values.size() * sizeof(float), view.byteLength);
  std::memcpy(values.data(),
              model.buffers.at(view.buffer).data.data() + view.byteOffset + accessor.byteOffset,
              values.size() * sizeof(float));
  return values;
}

// Rules of the glTF 2.0 specification that tinygltf does not check on load.
void expect_structurally_valid(const tinygltf::Model& model) {
  ASSERT_EQ(model.buffers.size(), 1u);
  EXPECT_EQ(model.buffers[0].data.size() % 4, 0u);
  for (const tinygltf::BufferView& view : model.bufferViews) {
    EXPECT_EQ(view.byteOffset % 4, 0u);
    EXPECT_LE(view.byteOffset + view.byteLength, model.buffers[0].data.size());
  }
  for (const tinygltf::Accessor& accessor : model.accessors) {
    EXPECT_EQ(accessor.byteOffset % 4, 0u);
    EXPECT_GT(accessor.count, 0u);
  }
  // Animation inputs: min/max present and right, times strictly increasing.
  for (const tinygltf::Animation& animation : model.animations) {
    for (const tinygltf::AnimationSampler& sampler : animation.samplers) {
      const tinygltf::Accessor& input = model.accessors.at(sampler.input);
      ASSERT_EQ(input.minValues.size(), 1u);
      ASSERT_EQ(input.maxValues.size(), 1u);
      const std::vector<float> times = read_floats(model, sampler.input);
      EXPECT_EQ(input.minValues[0], times.front());
      EXPECT_EQ(input.maxValues[0], times.back());
      for (size_t i = 1; i < times.size(); ++i) EXPECT_GT(times[i], times[i - 1]);
      EXPECT_EQ(sampler.interpolation, "LINEAR");
      const tinygltf::Accessor& output = model.accessors.at(sampler.output);
      EXPECT_EQ(output.count, input.count);
    }
    for (const tinygltf::AnimationChannel& channel : animation.channels) {
      if (channel.target_path != "rotation") continue;
      const std::vector<float> q = read_floats(model, animation.samplers[channel.sampler].output);
      for (size_t i = 0; i + 3 < q.size(); i += 4) {
        const double norm = std::sqrt(q[i] * q[i] + q[i + 1] * q[i + 1] + q[i + 2] * q[i + 2] +
                                      q[i + 3] * q[i + 3]);
        EXPECT_NEAR(norm, 1.0, 1e-6);
      }
    }
  }
  // Mesh positions: min/max present and tight.
  for (const tinygltf::Mesh& mesh : model.meshes) {
    for (const tinygltf::Primitive& primitive : mesh.primitives) {
      const int index = primitive.attributes.at("POSITION");
      const tinygltf::Accessor& accessor = model.accessors.at(index);
      ASSERT_EQ(accessor.minValues.size(), 3u);
      ASSERT_EQ(accessor.maxValues.size(), 3u);
      const std::vector<float> p = read_floats(model, index);
      for (int c = 0; c < 3; ++c) {
        float lo = p[c], hi = p[c];
        for (size_t i = c; i < p.size(); i += 3) lo = std::min(lo, p[i]), hi = std::max(hi, p[i]);
        EXPECT_EQ(accessor.minValues[c], lo);
        EXPECT_EQ(accessor.maxValues[c], hi);
      }
      EXPECT_EQ(primitive.attributes.count("JOINTS_0"), 1u);
      EXPECT_EQ(primitive.attributes.count("WEIGHTS_0"), 1u);
      EXPECT_GE(primitive.indices, 0);
    }
  }
}

const tinygltf::AnimationChannel* find_channel(const tinygltf::Animation& animation, int node,
                                               const std::string& path) {
  for (const tinygltf::AnimationChannel& channel : animation.channels) {
    if (channel.target_node == node && channel.target_path == path) return &channel;
  }
  return nullptr;
}

// Checks nodes, hierarchy, skin and animation values of `path` against `clip`.
void expect_glb_matches(const Clip& clip, const std::string& path, double unit_scale) {
  const tinygltf::Model model = load_glb(path);
  expect_structurally_valid(model);
  const Skeleton& skeleton = clip.skeleton;
  const int num_joints = skeleton.num_joints();
  int num_end_sites = 0;
  for (const Joint& joint : skeleton.joints()) num_end_sites += joint.end_site ? 1 : 0;
  ASSERT_EQ(static_cast<int>(model.nodes.size()), num_joints + num_end_sites + 1);

  // Joint nodes, then end sites, then the bone mesh.
  int next_end = num_joints;
  for (int j = 0; j < num_joints; ++j) {
    const tinygltf::Node& node = model.nodes[j];
    const Joint& joint = skeleton.joint(j);
    EXPECT_EQ(node.name, joint.name);
    std::vector<int> expected_children = skeleton.children(j);
    if (joint.end_site) {
      const tinygltf::Node& end = model.nodes[next_end];
      EXPECT_EQ(end.name, joint.name + "_end");
      ASSERT_EQ(end.translation.size(), 3u);
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(end.translation[c], (*joint.end_site)[c] * unit_scale, 1e-9);
      }
      expected_children.push_back(next_end++);
    }
    EXPECT_EQ(node.children, expected_children) << joint.name;
    const Vec3 offset = joint.offset * unit_scale;
    for (int c = 0; c < 3; ++c) {
      const double value = node.translation.empty() ? 0.0 : node.translation[c];
      EXPECT_NEAR(value, offset[c], 1e-9);
    }
  }
  const tinygltf::Node& mesh_node = model.nodes.back();
  EXPECT_EQ(mesh_node.mesh, 0);
  EXPECT_EQ(mesh_node.skin, 0);
  ASSERT_EQ(model.scenes.size(), 1u);
  EXPECT_EQ(model.scenes[0].nodes, (std::vector<int>{0, static_cast<int>(model.nodes.size()) - 1}));

  // Skin: every joint, inverse bind matrices undoing the rest positions.
  ASSERT_EQ(model.skins.size(), 1u);
  const tinygltf::Skin& skin = model.skins[0];
  ASSERT_EQ(static_cast<int>(skin.joints.size()), num_joints);
  for (int j = 0; j < num_joints; ++j) EXPECT_EQ(skin.joints[j], j);
  const std::vector<float> inverse_bind = read_floats(model, skin.inverseBindMatrices);
  ASSERT_EQ(static_cast<int>(inverse_bind.size()), 16 * num_joints);
  const GlobalPose rest = forward_kinematics(skeleton, rest_pose(skeleton));
  for (int j = 0; j < num_joints; ++j) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(inverse_bind[16 * j + 12 + c], -rest.positions[j][c] * unit_scale,
                  1e-6 * std::max(1.0, std::abs(rest.positions[j][c] * unit_scale)));
    }
  }

  // Animation: rotation channels for all joints, translations where they move.
  ASSERT_EQ(model.animations.size(), 1u);
  const tinygltf::Animation& animation = model.animations[0];
  EXPECT_EQ(animation.samplers.size(), animation.channels.size());
  int expected_channels = 0;
  for (int j = 0; j < num_joints; ++j) {
    expected_channels += 1 + (j == 0 || skeleton.has_translation_channels(j) ? 1 : 0);
  }
  EXPECT_EQ(static_cast<int>(animation.channels.size()), expected_channels);
  const int last = clip.num_frames() - 1;
  for (int j = 0; j < num_joints; ++j) {
    const auto* rotation = find_channel(animation, j, "rotation");
    ASSERT_NE(rotation, nullptr) << skeleton.joint(j).name;
    const auto& sampler = animation.samplers[rotation->sampler];
    const std::vector<float> times = read_floats(model, sampler.input);
    ASSERT_EQ(static_cast<int>(times.size()), clip.num_frames());
    EXPECT_NEAR(times.back(), last * clip.frame_time, 1e-5);
    const std::vector<float> q = read_floats(model, sampler.output);
    for (const int f : {0, last}) {
      const Quat written(q[4 * f + 3], q[4 * f], q[4 * f + 1], q[4 * f + 2]);  // x, y, z, w
      EXPECT_LT(quat_angle_between(written, clip.frames[f].rotations[j]), 1e-5)
          << skeleton.joint(j).name << " frame " << f;
    }
    const auto* translation = find_channel(animation, j, "translation");
    if (j == 0 || skeleton.has_translation_channels(j)) {
      ASSERT_NE(translation, nullptr) << skeleton.joint(j).name;
      const std::vector<float> t =
          read_floats(model, animation.samplers[translation->sampler].output);
      for (const int f : {0, last}) {
        for (int c = 0; c < 3; ++c) {
          const double expected = clip.frames[f].translations[j][c] * unit_scale;
          EXPECT_NEAR(t[3 * f + c], expected, 1e-6 * std::max(1.0, std::abs(expected)));
        }
      }
    } else {
      EXPECT_EQ(translation, nullptr) << skeleton.joint(j).name;
    }
  }
}

TEST(GlbWriter, SmallClipHasSkeletonSkinMeshAndAnimation) {
  const Clip clip = test::make_small_clip();
  const std::string path = test::temp_path("small.glb");
  write_glb(clip, path);
  expect_glb_matches(clip, path, 0.01);
  const tinygltf::Model model = load_glb(path);
  EXPECT_EQ(model.asset.version, "2.0");
  EXPECT_EQ(model.animations[0].name, "small");
  // Consecutive rotation keys stay in one hemisphere, so that any slerp takes the short way.
  for (const auto& sampler : model.animations[0].samplers) {
    if (model.accessors[sampler.output].type != TINYGLTF_TYPE_VEC4) continue;
    const std::vector<float> q = read_floats(model, sampler.output);
    for (size_t i = 4; i < q.size(); i += 4) {
      const float dot =
          q[i] * q[i - 4] + q[i + 1] * q[i - 3] + q[i + 2] * q[i - 2] + q[i + 3] * q[i - 1];
      EXPECT_GE(dot, 0.0f);
    }
  }
}

TEST(GlbWriter, RoundTripsThroughAssimpImport) {
  const Clip clip = test::make_small_clip(9);
  const std::string path = test::temp_path("round_trip.glb");
  write_glb(clip, path, {.unit_scale = 0.01});
  const Clip imported = import_scene(path);
  EXPECT_EQ(imported.num_frames(), clip.num_frames());
  EXPECT_NEAR(imported.fps(), 30.0, 1e-9);
  EXPECT_EQ(imported.skeleton.joint(0).name, "Hips");
  // Float storage: about 1e-7 relative of positions of a few metres, compared in centimetres.
  test::expect_same_world_positions(clip, imported, 100.0, 1e-3);
}

// Each bone stick is 6 vertices (base, tip, 4 around); its faces must wind counter-clockwise seen
// from outside, or viewers that cull back faces show the sticks inside out.
TEST(GlbWriter, BoneSticksFaceOutwards) {
  const Clip clip = test::make_small_clip(2);
  const std::string path = test::temp_path("sticks.glb");
  write_glb(clip, path);
  const tinygltf::Model model = load_glb(path);
  ASSERT_EQ(model.meshes.size(), 1u);
  const tinygltf::Primitive& primitive = model.meshes[0].primitives[0];
  const std::vector<float> p = read_floats(model, primitive.attributes.at("POSITION"));
  const tinygltf::Accessor& indices = model.accessors[primitive.indices];
  ASSERT_EQ(indices.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
  const tinygltf::BufferView& view = model.bufferViews[indices.bufferView];
  std::vector<uint16_t> index(indices.count);
  std::memcpy(index.data(), model.buffers[0].data.data() + view.byteOffset + indices.byteOffset,
              index.size() * sizeof(uint16_t));
  // Six sticks: hips-spine, spine-head, spine-arm, arm-hand and the head's and hand's end sites.
  EXPECT_EQ(p.size() / 3, 6u * 6);
  EXPECT_EQ(index.size(), 6u * 8 * 3);
  auto vertex = [&p](int i) { return Vec3(p[3 * i], p[3 * i + 1], p[3 * i + 2]); };
  for (size_t t = 0; t < index.size(); t += 3) {
    const Vec3 a = vertex(index[t]), b = vertex(index[t + 1]), c = vertex(index[t + 2]);
    const int stick = index[t] / 6;
    ASSERT_EQ(index[t + 1] / 6, stick);
    ASSERT_EQ(index[t + 2] / 6, stick);
    const Vec3 base = vertex(6 * stick), tip = vertex(6 * stick + 1);
    const Vec3 centroid = (a + b + c) / 3;
    const Vec3 axis = (tip - base).normalized();
    const Vec3 from_axis = centroid - (base + axis * (centroid - base).dot(axis));
    EXPECT_GT((b - a).cross(c - a).dot(from_axis), 0) << "triangle " << t / 3;
  }
}

TEST(GlbWriter, UnitScaleOneKeepsNumbers) {
  const Clip clip = test::make_small_clip(3);
  const std::string path = test::temp_path("unit.glb");
  write_glb(clip, path, {.unit_scale = 1.0});
  expect_glb_matches(clip, path, 1.0);
}

TEST(GlbWriter, SingleFrameClip) {
  const Clip clip = test::make_small_clip(1);
  const std::string path = test::temp_path("single.glb");
  write_glb(clip, path);
  expect_glb_matches(clip, path, 0.01);
  const Clip imported = import_scene(path);
  EXPECT_EQ(imported.num_frames(), 1);
  test::expect_same_world_positions(clip, imported, 100.0, 1e-3);
}

TEST(GlbWriter, RejectsBadUnitScaleAndUnwritablePath) {
  const Clip clip = test::make_small_clip(2);
  const std::string path = test::temp_path("bad.glb");
  EXPECT_THROW(write_glb(clip, path, {.unit_scale = 0.0}), Error);
  EXPECT_THROW(write_glb(clip, path, {.unit_scale = -1.0}), Error);
  EXPECT_FALSE(std::filesystem::exists(path));
  const std::string missing_dir = test::temp_path("no/such/dir/out.glb");
  try {
    write_glb(clip, missing_dir);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("out.glb"), std::string::npos) << e.what();
  }
}

TEST(GlbWriter, ReplacesAnExistingFile) {
  const std::string path = test::temp_path("replace.glb");
  write_glb(test::make_small_clip(2), path);
  const Clip longer = test::make_small_clip(6);
  write_glb(longer, path);
  EXPECT_EQ(import_scene(path).num_frames(), 6);
}

// The first BVH file (by name) of a folder of the data root.
std::string first_bvh(const std::string& folder) {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(test::data_path(folder))) {
    if (entry.path().extension() == ".bvh") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files.empty() ? "" : files.front();
}

// A whole real clip (or its first `max_frames`), written and checked as above, then re-imported.
void check_real_clip(const std::string& folder, int max_frames) {
  const std::string source = first_bvh(folder);
  ASSERT_FALSE(source.empty()) << "no BVH in " << folder;
  Clip clip = read_bvh(source);
  if (clip.num_frames() > max_frames) clip.frames.resize(max_frames);
  const std::string path = test::temp_path("real.glb");
  write_glb(clip, path, {.unit_scale = 0.01});
  expect_glb_matches(clip, path, 0.01);
  const Clip imported = import_scene(path);
  EXPECT_NEAR(imported.fps(), clip.fps(), 1e-3 * clip.fps()) << source;
  test::expect_same_world_positions(clip, imported, 100.0, 1e-3, 7);
}

TEST(GlbWriterData, LafanClip) {
  MIB_REQUIRE_DATA("lafan1/full");
  check_real_clip("lafan1/full", 1000000);
}

TEST(GlbWriterData, BandaiNamcoClipAnimatesEveryTranslation) {
  MIB_REQUIRE_DATA("bandai-namco/dataset-1/data");
  check_real_clip("bandai-namco/dataset-1/data", 1000000);
}

TEST(GlbWriterData, MannDogClipWithEndSites) {
  MIB_REQUIRE_DATA("mann-dog");
  check_real_clip("mann-dog", 1000000);
}

}  // namespace
}  // namespace mib
