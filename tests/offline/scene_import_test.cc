// Scene import through assimp: GLB files written by write_glb at several frame rates and sampling
// rates, a committed FBX fixture, and the errors for bad files.
#include "mib/offline/scene_import.h"

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "mib/core/clip_ops.h"
#include "mib/core/kinematics.h"
#include "mib/core/rotation.h"
#include "mib/offline/bvh.h"
#include "mib/offline/error.h"
#include "mib/offline/glb.h"
#include "offline/scene_test_support.h"
#include "test_support.h"

namespace mib {
namespace {

// The Error that `import_scene(path, options)` throws; fails the test if none.
std::string import_error(const std::string& path, const SceneImportOptions& options = {}) {
  try {
    import_scene(path, options);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "import_scene(" << path << ") did not throw";
  return "";
}

void expect_same_topology(const Skeleton& expected, const Skeleton& actual) {
  ASSERT_EQ(expected.num_joints(), actual.num_joints());
  EXPECT_EQ(actual.validate(), "");
  for (int j = 0; j < expected.num_joints(); ++j) {
    const Joint& joint = expected.joint(j);
    const int k = actual.find(joint.name);
    ASSERT_GE(k, 0) << joint.name;
    const Joint& imported = actual.joint(k);
    if (joint.parent < 0) {
      EXPECT_EQ(imported.parent, -1) << joint.name;
    } else {
      ASSERT_GE(imported.parent, 0) << joint.name;
      EXPECT_EQ(actual.joint(imported.parent).name, expected.joint(joint.parent).name);
    }
  }
}

TEST(SceneImport, GlbAtItsOwnRate) {
  const Clip clip = test::make_small_clip(7, 30.0);
  const std::string path = test::temp_path("own_rate.glb");
  write_glb(clip, path, {.unit_scale = 0.01});
  const Clip imported = import_scene(path);
  EXPECT_EQ(imported.validate(), "");
  EXPECT_EQ(imported.num_frames(), 7);
  EXPECT_DOUBLE_EQ(imported.fps(), 30.0);
  expect_same_topology(clip.skeleton, imported.skeleton);
  // glTF is in metres: the importer keeps the file's units.
  const int spine = imported.skeleton.find("Spine");
  EXPECT_NEAR(imported.skeleton.joint(spine).offset.y(), 0.12, 1e-7);
  test::expect_same_world_positions(clip, imported, 100.0, 1e-3);
  // Position channels where translations move (the root and LeftArm), rotations elsewhere, and
  // unanimated translations are exactly the offsets.
  EXPECT_EQ(imported.skeleton.joint(0).channels.size(), 6u);
  EXPECT_TRUE(imported.skeleton.has_translation_channels(imported.skeleton.find("LeftArm")));
  EXPECT_FALSE(imported.skeleton.has_translation_channels(spine));
  for (const Pose& pose : imported.frames) {
    EXPECT_EQ(pose.translations[spine], imported.skeleton.joint(spine).offset);
  }
}

TEST(SceneImport, DetectsTheFrameRateOfTheKeys) {
  for (const double fps : {24.0, 25.0, 60.0, 120.0, 29.97}) {
    SCOPED_TRACE(fps);
    const Clip clip = test::make_small_clip(11, fps);
    const std::string path = test::temp_path("rate.glb");
    write_glb(clip, path, {.unit_scale = 1.0});
    const Clip imported = import_scene(path);
    EXPECT_NEAR(imported.fps(), fps, 1e-5 * fps);
    EXPECT_EQ(imported.num_frames(), 11);
    test::expect_same_world_positions(clip, imported, 1.0, 1e-3);
  }
}

TEST(SceneImport, SamplesAtTheRequestedRateLikeResample) {
  const Clip clip = test::make_small_clip(7, 30.0);
  const std::string path = test::temp_path("resampled.glb");
  write_glb(clip, path, {.unit_scale = 1.0});
  for (const double fps : {60.0, 20.0, 45.0, 30.0}) {
    SCOPED_TRACE(fps);
    const Clip imported = import_scene(path, {.fps = fps});
    EXPECT_DOUBLE_EQ(imported.fps(), fps);
    // Keys interpolated with lerp and slerp, as resample interpolates frames.
    const Clip expected = resample(clip, fps);
    test::expect_same_world_positions(expected, imported, 1.0, 1e-3);
  }
}

// Exporters often put the skeleton under a node with an axis and unit conversion (Blender's
// armature object: a -90 degree turn about X and a scale of 0.01). The importer bakes it into the
// root, so world positions and rotations come out as the file shows them.
TEST(SceneImport, BakesTransformsAboveTheSkeletonIntoIt) {
  const Clip clip = test::make_small_clip(5);
  const std::string plain = test::temp_path("plain.glb");
  write_glb(clip, plain, {.unit_scale = 1.0});
  tinygltf::TinyGLTF gltf;
  tinygltf::Model model;
  std::string error, warning;
  ASSERT_TRUE(gltf.LoadBinaryFromFile(&model, &error, &warning, plain)) << error;
  const Quat turn(Eigen::AngleAxisd(-0.5 * std::acos(-1.0), Vec3::UnitX()));
  const double scale = 0.01;
  const Vec3 shift(1, 2, 3);
  tinygltf::Node armature;
  armature.name = "Armature";
  armature.rotation = {turn.x(), turn.y(), turn.z(), turn.w()};
  armature.scale = {scale, scale, scale};
  armature.translation = {shift.x(), shift.y(), shift.z()};
  armature.children = {0};
  model.nodes.push_back(armature);
  model.scenes[0].nodes[0] = static_cast<int>(model.nodes.size()) - 1;  // in place of the root
  const std::string wrapped = test::temp_path("armature.glb");
  ASSERT_TRUE(gltf.WriteGltfSceneToFile(&model, wrapped, false, true, false, true));

  const Clip imported = import_scene(wrapped);
  ASSERT_EQ(imported.skeleton.num_joints(), clip.skeleton.num_joints());
  EXPECT_EQ(imported.skeleton.joint(0).name, "Hips");  // the armature is no joint
  ASSERT_EQ(imported.num_frames(), clip.num_frames());
  for (int f = 0; f < clip.num_frames(); ++f) {
    const GlobalPose original = forward_kinematics(clip.skeleton, clip.frames[f]);
    const GlobalPose baked = forward_kinematics(imported.skeleton, imported.frames[f]);
    for (int j = 0; j < clip.skeleton.num_joints(); ++j) {
      const int k = imported.skeleton.find(clip.skeleton.joint(j).name);
      ASSERT_GE(k, 0);
      const Vec3 expected = shift + turn * (scale * original.positions[j]);
      EXPECT_LT((baked.positions[k] - expected).norm(), 1e-5) << clip.skeleton.joint(j).name;
      EXPECT_LT(quat_angle_between(baked.rotations[k], turn * original.rotations[j]), 1e-5);
    }
  }
}

TEST(SceneImport, MissingFileNamesIt) {
  const std::string path = test::temp_path("missing.glb");
  const std::string message = import_error(path);
  EXPECT_NE(message.find(path), std::string::npos) << message;
}

TEST(SceneImport, GarbageFileNamesItAndGivesAssimpsReason) {
  const std::string path = test::temp_path("garbage.glb");
  std::ofstream(path) << "this is not a glTF file";
  const std::string message = import_error(path);
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("cannot import: "), std::string::npos) << message;
  EXPECT_GT(message.size(), message.find("cannot import: ") + 16) << "assimp's reason is empty";
}

TEST(SceneImport, FileWithoutAnimationIsAnError) {
  Clip clip = test::make_small_clip(2);
  clip.frames.clear();  // write_glb then writes the skeleton and skin only
  const std::string path = test::temp_path("still.glb");
  write_glb(clip, path);
  const std::string message = import_error(path);
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("no animation"), std::string::npos) << message;
}

TEST(SceneImport, RejectsBadSamplingRate) {
  const std::string path = test::temp_path("rate.glb");
  write_glb(test::make_small_clip(2), path);
  EXPECT_THROW(import_scene(path, {.fps = -30.0}), Error);
  EXPECT_THROW(import_scene(path, {.fps = std::numeric_limits<double>::quiet_NaN()}), Error);
}

// tests/data/fbx/convert_small.fbx was made from tests/data/bvh/convert_small.bvh (see the README
// beside it): an ASCII FBX 7.4 with LimbNodes, a skinned mesh, a 24 fps time mode and keys every
// 1/30 s, in centimetres.
TEST(SceneImport, FbxFixtureMatchesItsBvhSource) {
  const Clip source = read_bvh(test::fixture_path("bvh/convert_small.bvh"));
  const Clip imported = import_scene(test::fixture_path("fbx/convert_small.fbx"));
  EXPECT_EQ(imported.validate(), "");
  EXPECT_EQ(imported.num_frames(), source.num_frames());
  EXPECT_NEAR(imported.fps(), 30.0, 1e-9);
  expect_same_topology(source.skeleton, imported.skeleton);
  EXPECT_EQ(imported.skeleton.joint(0).name, "Hips");
  // FBX units are kept: the file is in centimetres like its source.
  test::expect_same_world_positions(source, imported, 1.0, 1e-3);
  EXPECT_STREQ(guess_length_unit(imported), "cm");
}

TEST(SceneImport, FbxFixtureAtAnotherRate) {
  const Clip imported = import_scene(test::fixture_path("fbx/convert_small.fbx"), {.fps = 60.0});
  EXPECT_EQ(imported.num_frames(), 9);  // 4 frames of 1/30 s, sampled every 1/60 s
  const Clip at_own_rate = import_scene(test::fixture_path("fbx/convert_small.fbx"));
  // Every other frame falls on a key.
  for (int f = 0; f < at_own_rate.num_frames(); ++f) {
    for (int j = 0; j < imported.skeleton.num_joints(); ++j) {
      EXPECT_LT(quat_angle_between(imported.frames[2 * f].rotations[j],
                                   at_own_rate.frames[f].rotations[j]),
                1e-6);
    }
  }
}

}  // namespace
}  // namespace mib
