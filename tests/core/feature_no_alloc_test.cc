// The per-frame feature path allocates nothing once its buffers are sized: filling states from a
// sequence, encoding X and Y, and decoding Y. Counted by replacing the global operator new in this
// test program (Eigen's fixed-size math never allocates; its dynamic vectors are the caller's).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "core/feature_test_support.h"
#include "mib/core/character_state.h"
#include "mib/core/input_encoder.h"
#include "mib/core/output_decoder.h"
#include "mib/core/output_encoder.h"
#include "mib/core/training_sample.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// GCC cannot see that operator new is replaced as well, and takes the free() below for a mismatch.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace mib {
namespace {

TEST(FeatureNoAlloc, EncodingAndDecodingAFrameAllocatesNothing) {
  const Clip clip = test::make_random_clip(test::make_biped(), 60, 2);
  const MotionSequence sequence = test::build_sequence(clip, test::biped_feature_profile());
  const PhaseSeries phases = test::make_phases(sequence.num_frames(), 5, 30.0);
  FeatureDims d;
  d.joints = sequence.clip.skeleton.num_joints();
  d.contacts = 4;
  d.phase_channels = 5;
  d.styles = 3;
  const FeatureLayout layout(d);
  const std::vector<int> bones = feature_bones(sequence.clip.skeleton, 0);
  const std::vector<float> style = {0.0f, 1.0f, 0.0f};
  TrainingSampleEncoder encoder(layout, bones);
  CharacterState current, next;
  current.resize(d);
  next.resize(d);
  TargetState target;
  target.resize(d.joints);
  Eigen::VectorXf x(layout.input_size()), y(layout.output_size());
  std::vector<BoneState> decoded(d.joints);
  std::vector<TrajectoryKey> keys(kFutureKeys);
  std::vector<float> contacts(d.contacts), styles(kPhaseUpdateKeys * d.styles);
  std::vector<PhaseUpdate> updates(kPhaseUpdateKeys * d.phase_channels);
  RootPrediction root;

  const long before = g_allocations.load();
  bool ok = true;
  for (int f = 0; f + 1 < sequence.num_frames(); f += 7) {
    ok = ok && encoder.encode(sequence, &phases, style, f, 1.0, x, y);
    ok = ok && character_state_at_frame(sequence, bones, &phases, style, f, &current);
    ok = ok && character_state_at_frame(sequence, bones, &phases, style, f + 1, &next);
    ok = ok && target_state_at_frame(sequence, bones, f + 1, &target);
    ok = ok && encode_input(layout, current, next.trajectory, target, 1.0 / 30, x);
    ok = ok && encode_output(layout, current.root, next, target, y);
    ok = ok && decode_root(layout, y, current.root, &root);
    ok = ok && decode_goal_root(layout, y, target.root, &root);
    ok = ok && decode_trajectory(layout, y, root.root, keys);
    ok = ok && decode_goal_trajectory(layout, y, target.root, keys);
    ok = ok && decode_posture(layout, y, root.root, decoded);
    ok = ok && decode_goal_posture(layout, y, target, decoded);
    ok = ok && decode_contacts(layout, y, contacts);
    ok = ok && decode_key_styles(layout, y, styles);
    ok = ok && decode_phase_update(layout, y, updates);
  }
  const long allocations = g_allocations.load() - before;
  EXPECT_TRUE(ok);
  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace mib
