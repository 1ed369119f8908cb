// The feature encoders and decoder: a straight walk checked by hand, decoding as the inverse of
// encoding, training samples against direct encoder calls, key frames at 30 and 60 fps, and the
// mirror symmetry of features.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "core/feature_test_support.h"
#include "mib/core/character_state.h"
#include "mib/core/input_encoder.h"
#include "mib/core/mirror.h"
#include "mib/core/output_decoder.h"
#include "mib/core/output_encoder.h"
#include "mib/core/training_sample.h"

namespace mib {
namespace {

constexpr double kTol = 1e-5;  // features are float

FeatureDims walker_dims(const MotionSequence& sequence, int phases = 0, int styles = 0) {
  FeatureDims d;
  d.joints =
      static_cast<int>(feature_bones(sequence.clip.skeleton, sequence.root_bones.hips).size());
  d.contacts = static_cast<int>(sequence.sensors.size());
  d.phase_channels = phases;
  d.styles = styles;
  return d;
}

// Value `name` of block `block`, item `item`, at `index` within the item.
float at(const Eigen::VectorXf& v, const FeatureBlock& block, int item, int index) {
  return v[block.offset + item * block.item_size + index];
}

TEST(FeatureEncoder, StraightWalkByHand) {
  const MotionSequence sequence =
      test::build_sequence(test::make_straight_walker(120, 30.0), test::biped_feature_profile());
  const FeatureLayout layout(walker_dims(sequence));
  TrainingSampleEncoder encoder(layout, feature_bones(sequence.clip.skeleton, 0));
  Eigen::VectorXf x(layout.input_size()), y(layout.output_size());
  const int frame = 30;
  ASSERT_TRUE(encoder.encode(sequence, nullptr, {}, frame, 30.0, x, y));

  // Input trajectory (next frame's window, t_next = 31/30 s) in the target root frame (frame 60,
  // z = 2 m): key k lies at z = 31/30 + tau_k - 2, facing +Z at 1 m/s; time t_k = 1 - tau_k.
  const FeatureBlock& traj = layout.block(InputBlock::kTrajectory);
  for (int k = 0; k < kFeatureKeys; ++k) {
    const double tau = (k - 6) / 6.0;
    EXPECT_NEAR(at(x, traj, k, 0), 0.0, kTol) << k;
    EXPECT_NEAR(at(x, traj, k, 1), 31.0 / 30.0 + tau - 2.0, kTol) << k;
    EXPECT_NEAR(at(x, traj, k, 2), 0.0, kTol);
    EXPECT_NEAR(at(x, traj, k, 3), 1.0, kTol);
    EXPECT_NEAR(at(x, traj, k, 4), 0.0, kTol);
    EXPECT_NEAR(at(x, traj, k, 5), 1.0, kTol);
    EXPECT_NEAR(at(x, traj, k, 6), 1.0 - tau, kTol);
  }
  // Current hips in the current root: 0.9 m up, moving forward at 1 m/s; the target hips 1 m
  // ahead.
  const FeatureBlock& posture = layout.block(InputBlock::kPosture);
  // The hips' local Z (forward) points to the character's left, +X.
  const float hips_now[12] = {0, 0.9f, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int i = 0; i < 12; ++i) EXPECT_NEAR(at(x, posture, 0, i), hips_now[i], kTol) << i;
  const FeatureBlock& target = layout.block(InputBlock::kTarget);
  EXPECT_NEAR(at(x, target, 0, 1), 0.9, kTol);
  EXPECT_NEAR(at(x, target, 0, 2), 1.0, kTol);

  // Output: the next root 1/30 m ahead of the current one; the future keys of the next frame in
  // its own frame, key 12 at (0, 1) m with velocity (0, 1).
  const FeatureBlock& root = layout.block(OutputBlock::kRoot);
  const float root_expected[6] = {0, 1.0f / 30, 0, 1, 0, 1};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(at(y, root, 0, i), root_expected[i], kTol) << i;
  EXPECT_NEAR(at(y, layout.block(OutputBlock::kGoalRoot), 0, 1), 31.0 / 30 - 2.0, kTol);
  const FeatureBlock& future = layout.block(OutputBlock::kTrajectory);
  for (int i = 0; i < kFutureKeys; ++i) {
    EXPECT_NEAR(at(y, future, i, 0), 0.0, kTol);
    EXPECT_NEAR(at(y, future, i, 1), (i + 1) / 6.0, kTol) << "key " << 7 + i;
    EXPECT_NEAR(at(y, future, i, 5), 1.0, kTol);
  }
  EXPECT_NEAR(at(y, future, 5, 1), 1.0, kTol);  // key 12: (0, 1) m
  EXPECT_NEAR(at(y, future, 5, 4), 0.0, kTol);
  EXPECT_NEAR(at(y, future, 5, 5), 1.0, kTol);  // velocity (0, 1)
  // Goal posture: every bone of the static pose sits 29/30 m behind its target counterpart.
  const FeatureBlock& goal = layout.block(OutputBlock::kGoalPosture);
  for (int j = 0; j < layout.dims().joints; ++j) {
    EXPECT_NEAR(at(y, goal, j, 0), 0.0, kTol);
    EXPECT_NEAR(at(y, goal, j, 1), 0.0, kTol);
    EXPECT_NEAR(at(y, goal, j, 2), 31.0 / 30 - 2.0, kTol) << j;
    EXPECT_NEAR(at(y, goal, j, 11), 1.0, kTol);
  }
}

TEST(FeatureEncoder, TimeFeatureKeepsTheUnroundedOffset) {
  const MotionSequence sequence =
      test::build_sequence(test::make_straight_walker(120, 30.0), test::biped_feature_profile());
  const FeatureLayout layout(walker_dims(sequence));
  TrainingSampleEncoder encoder(layout, feature_bones(sequence.clip.skeleton, 0));
  Eigen::VectorXf x(layout.input_size()), y(layout.output_size());
  ASSERT_TRUE(encoder.encode(sequence, nullptr, {}, 10, 12.4, x, y));
  // Target at frame round(22.4) = 22; time 12.4 / 30 s.
  EXPECT_NEAR(encoder.target().root.position.z(), 22.0 / 30, 1e-9);
  EXPECT_FLOAT_EQ(at(x, layout.block(InputBlock::kTrajectory), 6, 6),
                  static_cast<float>(12.4 / 30));
  EXPECT_EQ(target_frame(10, 12.5), 23);  // halves round away from zero
  // Outside the clip: the pair or the target.
  EXPECT_FALSE(encoder.encode(sequence, nullptr, {}, 119, 1.0, x, y));
  EXPECT_FALSE(encoder.encode(sequence, nullptr, {}, 100, 19.6, x, y));
  EXPECT_TRUE(encoder.encode(sequence, nullptr, {}, 100, 19.4, x, y));
}

TEST(FeatureEncoder, KeyFramesComeFromTimesAtAnyRate) {
  EXPECT_EQ(key_frame(100, 0, 30.0), 70);
  EXPECT_EQ(key_frame(100, 12, 30.0), 130);
  EXPECT_EQ(key_frame(100, 7, 30.0), 105);
  EXPECT_EQ(key_frame(100, 0, 60.0), 40);
  EXPECT_EQ(key_frame(100, 5, 60.0), 90);
  EXPECT_EQ(key_frame(100, 12, 60.0), 160);
  EXPECT_EQ(key_frame(100, 1, 25.0), 79);  // -5/6 s * 25 = -20.8
}

TEST(FeatureEncoder, SixtyFpsWalkGivesTheSameTrajectoryAsThirty) {
  // Keys are at times: the same walk sampled at 60 fps has the same key positions.
  const MotionSequence s30 = test::build_sequence(test::make_straight_walker(120, 30.0),
                                                  test::biped_feature_profile(30.0));
  const MotionSequence s60 = test::build_sequence(test::make_straight_walker(240, 60.0),
                                                  test::biped_feature_profile(60.0));
  const FeatureLayout layout(walker_dims(s30));
  TrainingSampleEncoder e30(layout, feature_bones(s30.clip.skeleton, 0));
  TrainingSampleEncoder e60(layout, feature_bones(s60.clip.skeleton, 0));
  Eigen::VectorXf x30(layout.input_size()), y30(layout.output_size());
  Eigen::VectorXf x60(layout.input_size()), y60(layout.output_size());
  ASSERT_TRUE(e30.encode(s30, nullptr, {}, 30, 30.0, x30, y30));
  ASSERT_TRUE(e60.encode(s60, nullptr, {}, 60, 60.0, x60, y60));
  // Frame 30 at 30 fps and frame 60 at 60 fps are the same time, and both targets lie 1 s
  // ahead; only the next frame differs (1/30 vs 1/60 s later).
  const FeatureBlock& traj = layout.block(InputBlock::kTrajectory);
  for (int k = 0; k < kFeatureKeys; ++k) {
    EXPECT_NEAR(at(x60, traj, k, 1) - at(x30, traj, k, 1), 1.0 / 60 - 1.0 / 30, kTol) << k;
    EXPECT_NEAR(at(x60, traj, k, 6), at(x30, traj, k, 6), kTol) << k;
  }
  EXPECT_NEAR(at(y60, layout.block(OutputBlock::kRoot), 0, 1), 1.0 / 60, kTol);
}

// A state with random (but valid) content, for round trips.
void randomise(std::mt19937& rng, const FeatureDims& d, CharacterState* s) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  s->resize(d);
  auto ground = [&] { return Vec3(3 * u(rng), 0.0, 3 * u(rng)); };
  s->root.position = ground();
  s->root.rotation = quat_from_yaw(kPi * u(rng));
  s->root_velocity = ground();
  for (BoneState& b : s->bones) {
    const Quat q = test::random_rotation(rng, kPi);
    b.position = Vec3(u(rng), 1 + u(rng), u(rng)) + s->root.position;
    b.forward = q * Vec3::UnitZ();
    b.up = q * Vec3::UnitY();
    b.velocity = Vec3(u(rng), u(rng), u(rng));
  }
  for (TrajectoryKey& key : s->trajectory.keys) {
    key.position = ground();
    key.direction = quat_from_yaw(kPi * u(rng)) * Vec3::UnitZ();
    key.velocity = ground();
  }
  for (float& v : s->trajectory.styles) v = static_cast<float>(0.5 + 0.5 * u(rng));
  for (float& v : s->contacts) v = u(rng) > 0 ? 1.0f : 0.0f;
  for (PhaseSample& p : s->phases) {
    p.phase = wrap_phase(u(rng));
    p.amplitude = static_cast<float>(1 + u(rng));
    p.frequency = static_cast<float>(2 + u(rng));
  }
}

void expect_near(const Vec3& a, const Vec3& b, const char* what) {
  EXPECT_LT((a - b).norm(), 1e-5) << what << ": " << a.transpose() << " vs " << b.transpose();
}

TEST(FeatureDecoder, DecodesEveryOutputBlockBackToTheEncodedState) {
  FeatureDims d;
  d.joints = 7;
  d.contacts = 3;
  d.phase_channels = 2;
  d.styles = 2;
  for (const bool goal : {true, false}) {
    d.goal_outputs = goal;
    const FeatureLayout layout(d);
    std::mt19937 rng(3);
    CharacterState current, next;
    randomise(rng, d, &current);
    randomise(rng, d, &next);
    TargetState target;
    target.resize(d.joints);
    CharacterState target_source;
    randomise(rng, d, &target_source);
    target.root = target_source.root;
    target.bones = target_source.bones;
    Eigen::VectorXf y(layout.output_size());
    ASSERT_TRUE(encode_output(layout, current.root, next, target, y));

    RootPrediction root;
    ASSERT_TRUE(decode_root(layout, y, current.root, &root));
    expect_near(root.root.position, next.root.position, "root position");
    EXPECT_LT(root.root.rotation.angularDistance(next.root.rotation), 1e-5);
    expect_near(root.velocity, next.root_velocity, "root velocity");
    EXPECT_EQ(decode_goal_root(layout, y, target.root, &root), goal);
    if (goal) expect_near(root.root.position, next.root.position, "goal root position");

    std::vector<TrajectoryKey> keys(kFutureKeys);
    for (const bool goal_keys : {false, true}) {
      const bool ok = goal_keys ? decode_goal_trajectory(layout, y, target.root, keys)
                                : decode_trajectory(layout, y, next.root, keys);
      ASSERT_EQ(ok, !goal_keys || goal);
      if (!ok) continue;
      for (int i = 0; i < kFutureKeys; ++i) {
        const TrajectoryKey& expected = next.trajectory.keys[kFirstFutureKey + i];
        expect_near(keys[i].position, expected.position, "key position");
        expect_near(keys[i].direction, expected.direction, "key direction");
        expect_near(keys[i].velocity, expected.velocity, "key velocity");
      }
    }
    std::vector<float> styles(kPhaseUpdateKeys * d.styles);
    ASSERT_TRUE(decode_key_styles(layout, y, styles));
    for (size_t i = 0; i < styles.size(); ++i) {
      EXPECT_EQ(styles[i], next.trajectory.styles[kTrajectoryPivot * d.styles + i]);
    }

    std::vector<BoneState> bones(d.joints);
    for (const bool goal_bones : {false, true}) {
      const bool ok = goal_bones ? decode_goal_posture(layout, y, target, bones)
                                 : decode_posture(layout, y, next.root, bones);
      ASSERT_EQ(ok, !goal_bones || goal);
      if (!ok) continue;
      for (int j = 0; j < d.joints; ++j) {
        expect_near(bones[j].position, next.bones[j].position, "bone position");
        expect_near(bones[j].forward, next.bones[j].forward, "bone forward");
        expect_near(bones[j].up, next.bones[j].up, "bone up");
        expect_near(bones[j].velocity, next.bones[j].velocity, "bone velocity");
      }
    }
    std::vector<float> contacts(d.contacts);
    ASSERT_TRUE(decode_contacts(layout, y, contacts));
    for (int c = 0; c < d.contacts; ++c) {
      EXPECT_EQ(contacts[c], next.contacts[kTrajectoryPivot * d.contacts + c]);
    }
    std::vector<PhaseUpdate> updates(kPhaseUpdateKeys * d.phase_channels);
    ASSERT_TRUE(decode_phase_update(layout, y, updates));
    for (size_t i = 0; i < updates.size(); ++i) {
      const PhaseSample& p = next.phases[kFirstPhaseUpdateKey * d.phase_channels + i];
      EXPECT_EQ(updates[i].amplitude, p.amplitude);
      EXPECT_EQ(updates[i].frequency, p.frequency);
      EXPECT_NEAR(std::atan2(updates[i].x, updates[i].y) / (2 * kPi),
                  phase_difference(0.0f, p.phase), 1e-6);
    }
  }
}

TEST(FeatureEncoder, RejectsSizesThatDoNotMatchTheLayout) {
  FeatureDims d;
  d.joints = 3;
  d.contacts = 2;
  const FeatureLayout layout(d);
  CharacterState state;
  state.resize(d);
  TargetState target;
  target.resize(3);
  Eigen::VectorXf x(layout.input_size()), y(layout.output_size());
  EXPECT_TRUE(encode_input(layout, state, state.trajectory, target, 1.0, x));
  EXPECT_TRUE(encode_output(layout, state.root, state, target, y));
  Eigen::VectorXf short_x(layout.input_size() - 1);
  EXPECT_FALSE(encode_input(layout, state, state.trajectory, target, 1.0, short_x));
  target.resize(2);
  EXPECT_FALSE(encode_output(layout, state.root, state, target, y));
  FeatureDims with_phases = d;
  with_phases.phase_channels = 1;
  EXPECT_FALSE(encode_input(FeatureLayout(with_phases), state, state.trajectory, target, 1.0, x));
  std::vector<BoneState> bones(2);
  EXPECT_FALSE(decode_posture(layout, y, state.root, bones));
}

// The training-sample path against the encoders called directly on states assembled by hand, the
// way the runtime will: the same numbers, bit for bit.
TEST(FeatureEncoder, TrainingSampleMatchesDirectEncoderCallsBitForBit) {
  const Clip clip = test::make_random_clip(test::make_biped(), 90, 11);
  const MotionSequence sequence = test::build_sequence(clip, test::biped_feature_profile());
  const int n = sequence.num_frames();
  const PhaseSeries phases = test::make_phases(n, 3, 30.0);
  const std::vector<float> style = {0.0f, 1.0f};
  const FeatureLayout layout(walker_dims(sequence, 3, 2));
  const std::vector<int> bones = feature_bones(sequence.clip.skeleton, 0);
  TrainingSampleEncoder encoder(layout, bones);
  Eigen::VectorXf x(layout.input_size()), y(layout.output_size());
  Eigen::VectorXf x2(layout.input_size()), y2(layout.output_size());

  auto state_by_hand = [&](int f, CharacterState* s) {
    s->resize(layout.dims());
    s->root = sequence.roots.roots[f];
    s->root_velocity = sequence.roots.velocities[f];
    for (size_t b = 0; b < bones.size(); ++b) {
      const int j = bones[b];
      const Quat& q = sequence.poses[f].rotations[j];
      s->bones[b].position = sequence.poses[f].positions[j];
      s->bones[b].forward = q * Vec3::UnitZ();
      s->bones[b].up = q * Vec3::UnitY();
      const int a = f > 0 ? f - 1 : 0;
      const int c = f > 0 ? f : 1;
      s->bones[b].velocity =
          (sequence.poses[c].positions[j] - sequence.poses[a].positions[j]) * sequence.fps();
    }
    s->trajectory.keys = trajectory_window(sequence.roots, f);
    for (int k = 0; k < kFeatureKeys; ++k) {
      s->trajectory.styles[2 * k] = style[0];
      s->trajectory.styles[2 * k + 1] = style[1];
      const int key = f + 5 * (k - 6);
      if (k < kContactKeys) {
        for (int c = 0; c < 4; ++c)
          s->contacts[4 * k + c] = sequence.contacts[reflect_index(key, n)][c];
      }
      for (int c = 0; c < 3; ++c) s->phases[3 * k + c] = phase_sample(phases, key, c);
    }
  };
  for (const int f : {0, 1, 7, 44, 80, 88}) {
    const double offset = std::min(1.7 + f % 13, n - 1.0 - f);
    ASSERT_TRUE(encoder.encode(sequence, &phases, style, f, offset, x, y)) << f;
    CharacterState current, next;
    state_by_hand(f, &current);
    state_by_hand(f + 1, &next);
    TargetState target;
    target.resize(layout.dims().joints);
    const int t = f + static_cast<int>(std::lround(offset));
    CharacterState target_state;
    state_by_hand(t, &target_state);
    target.root = target_state.root;
    target.bones = target_state.bones;
    ASSERT_TRUE(
        encode_input(layout, current, next.trajectory, target, offset / sequence.fps(), x2));
    ASSERT_TRUE(encode_output(layout, current.root, next, target, y2));
    EXPECT_EQ(std::memcmp(x.data(), x2.data(), sizeof(float) * x.size()), 0) << "frame " << f;
    EXPECT_EQ(std::memcmp(y.data(), y2.data(), sizeof(float) * y.size()), 0) << "frame " << f;
  }
}

// Mirroring a clip mirrors its features: in every root frame the lateral axis is x, so lateral
// components change sign and left and right bones and sensors swap. The test biped is symmetric
// about its bones' local Z axis, so a mirrored bone's forward (local Z) also turns around.
TEST(FeatureEncoder, MirroredClipGivesMirroredFeatures) {
  const Clip clip = test::make_random_clip(test::make_biped(), 80, 5);
  SkeletonProfile profile = test::biped_feature_profile();
  // Generous thresholds, so that the random motion has contacts to swap.
  for (ContactBone& contact : profile.contacts) {
    contact.height_threshold = 0.8;
    contact.velocity_threshold = 100.0;
  }
  const MotionSequence original = test::build_sequence(clip, profile, false);
  const MotionSequence mirrored = test::build_sequence(clip, profile, true);
  const FeatureLayout layout(walker_dims(original));
  const std::vector<int> bones = feature_bones(original.clip.skeleton, 0);
  const MirrorMap map = mirror_map_from_names(original.clip.skeleton);
  const int sensor_partner[4] = {1, 0, 3, 2};  // LeftHand, RightHand, LeftFoot, RightFoot
  TrainingSampleEncoder a(layout, bones), b(layout, bones);
  Eigen::VectorXf xa(layout.input_size()), ya(layout.output_size());
  Eigen::VectorXf xb(layout.input_size()), yb(layout.output_size());
  int contacts_seen = 0;
  for (const int f : {0, 20, 50, 77}) {
    const double offset = std::min(23.3, 79.0 - f);
    ASSERT_TRUE(a.encode(original, nullptr, {}, f, offset, xa, ya));
    ASSERT_TRUE(b.encode(mirrored, nullptr, {}, f, offset, xb, yb));
    // Root-like items: pos.x, pos.z, dir.x, dir.z, vel.x, vel.z: x components flip.
    auto expect_root_items = [&](const Eigen::VectorXf& va, const Eigen::VectorXf& vb,
                                 const FeatureBlock& block) {
      for (int i = 0; i < block.items; ++i) {
        for (int v = 0; v < block.item_size; ++v) {
          const double sign = (v < kRootValues && v % 2 == 0) ? -1.0 : 1.0;
          EXPECT_NEAR(at(vb, block, i, v), sign * at(va, block, i, v), 1e-5)
              << block.name << " item " << i << " value " << v << " frame " << f;
        }
      }
    };
    auto expect_bones = [&](const Eigen::VectorXf& va, const Eigen::VectorXf& vb,
                            const FeatureBlock& block) {
      // pos, fwd, up, vel; x flips; forward flips as a whole.
      const double signs[12] = {-1, 1, 1, 1, -1, -1, -1, 1, 1, -1, 1, 1};
      for (int j = 0; j < block.items; ++j) {
        for (int v = 0; v < kBoneValues; ++v) {
          EXPECT_NEAR(at(vb, block, j, v), signs[v] * at(va, block, map[j], v), 1e-5)
              << block.name << " bone " << original.clip.skeleton.joint(j).name << " value " << v
              << " frame " << f;
        }
      }
    };
    expect_root_items(xa, xb, layout.block(InputBlock::kTrajectory));
    expect_bones(xa, xb, layout.block(InputBlock::kPosture));
    expect_bones(xa, xb, layout.block(InputBlock::kTarget));
    const FeatureBlock& contacts = layout.block(InputBlock::kContacts);
    for (int k = 0; k < kContactKeys; ++k) {
      for (int c = 0; c < 4; ++c) {
        EXPECT_EQ(at(xb, contacts, k, c), at(xa, contacts, k, sensor_partner[c]));
        contacts_seen += at(xa, contacts, k, c) > 0.5f;
      }
    }
    for (const OutputBlock block : {OutputBlock::kRoot, OutputBlock::kGoalRoot,
                                    OutputBlock::kTrajectory, OutputBlock::kGoalTrajectory}) {
      expect_root_items(ya, yb, layout.block(block));
    }
    expect_bones(ya, yb, layout.block(OutputBlock::kPosture));
    expect_bones(ya, yb, layout.block(OutputBlock::kGoalPosture));
  }
  EXPECT_GT(contacts_seen, 0);  // the contact check above is not vacuous
}

}  // namespace
}  // namespace mib
