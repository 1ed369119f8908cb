// Contact phases on real motion capture: mirroring swaps the feet, walking feet cycle at the step
// rate, and sensors that never touch the ground stay silent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "mib/core/contact_phases.h"
#include "mib/core/motion_sequence.h"
#include "mib/offline/bvh.h"
#include "mib/offline/profile_io.h"
#include "test_support.h"

namespace mib {
namespace {

MotionSequence build(const Clip& clip, const std::string& profile_name, bool mirrored) {
  const SkeletonProfile profile =
      read_profile(std::string(MIB_SOURCE_DIR) + "/profiles/" + profile_name + ".json");
  MotionSequence sequence;
  MotionSequenceOptions options;
  options.mirrored = mirrored;
  std::string error;
  EXPECT_TRUE(build_motion_sequence(clip, profile, options, &sequence, &error)) << error;
  return sequence;
}

double median(std::vector<double> values) {
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

// Cycles per second of one sensor from its contacts alone: the median time between touch-downs,
// ignoring touch-downs that end a flicker of one or two frames off the ground.
double step_rate(const MotionSequence& sequence, int sensor, int* touch_downs) {
  std::vector<int> onsets;
  int off_since = -100;
  for (int i = 1; i < sequence.num_frames(); ++i) {
    const bool on = sequence.contacts[i][sensor] > 0.5f;
    const bool was_on = sequence.contacts[i - 1][sensor] > 0.5f;
    if (was_on && !on) off_since = i;
    if (on && !was_on && i - off_since > 2) onsets.push_back(i);
  }
  *touch_downs = static_cast<int>(onsets.size());
  std::vector<double> intervals;
  for (size_t k = 1; k < onsets.size(); ++k) intervals.push_back(onsets[k] - onsets[k - 1]);
  return intervals.empty() ? 0.0 : sequence.fps() / median(intervals);
}

TEST(ContactPhasesData, MirroringSwapsTheFootChannels) {
  MIB_REQUIRE_DATA("lafan1/full/walk4_subject1.bvh");
  Clip clip = read_bvh(test::data_path("lafan1/full/walk4_subject1.bvh"));
  clip.frames.resize(600);
  const PhaseSeries original = contact_phases(build(clip, "lafan1", false));
  const PhaseSeries mirrored = contact_phases(build(clip, "lafan1", true));
  ASSERT_EQ(original.num_channels(), 5);  // Hips, LeftHand, RightHand, LeftFoot, RightFoot
  ASSERT_EQ(mirrored.num_frames(), original.num_frames());
  const int left = 3, right = 4;
  double worst_phase = 0.0, worst_amplitude = 0.0, worst_frequency = 0.0;
  for (int i = 0; i < original.num_frames(); ++i) {
    for (const auto& [a, b] : {std::pair{left, right}, std::pair{right, left}}) {
      worst_phase = std::max(worst_phase, std::abs(static_cast<double>(phase_difference(
                                              original.phase(i, a), mirrored.phase(i, b)))));
      worst_amplitude = std::max(
          worst_amplitude,
          std::abs(static_cast<double>(original.amplitude(i, a) - mirrored.amplitude(i, b))));
      worst_frequency = std::max(
          worst_frequency,
          std::abs(static_cast<double>(original.frequency(i, a) - mirrored.frequency(i, b))));
    }
  }
  // The rig is symmetric to ~1e-5 cm, so the swapped channels agree up to float rounding.
  EXPECT_LT(worst_phase, 1e-3);
  EXPECT_LT(worst_amplitude, 1e-3);
  EXPECT_LT(worst_frequency, 1e-3);
  // ...and the check is not trivial: the two feet differ (this part of the take is mostly
  // standing and shuffling, so they are not simply half a cycle apart).
  double most_apart = 0.0, amplitude_gap = 0.0;
  for (int i = 0; i < original.num_frames(); ++i) {
    most_apart = std::max(most_apart, std::abs(static_cast<double>(phase_difference(
                                          original.phase(i, left), original.phase(i, right)))));
    amplitude_gap = std::max(
        amplitude_gap,
        std::abs(static_cast<double>(original.amplitude(i, left) - original.amplitude(i, right))));
  }
  EXPECT_GT(most_apart, 0.25);
  EXPECT_GT(amplitude_gap, 0.1);
}

TEST(ContactPhasesData, WalkingFeetCycleAtTheStepRate) {
  for (const char* name : {"bandai-namco/dataset-1/data/dataset-1_walk_normal_001.bvh",
                           "bandai-namco/dataset-2/data/dataset-2_walk_normal_001.bvh"}) {
    MIB_REQUIRE_DATA(name);
    const MotionSequence sequence = build(read_bvh(test::data_path(name)), "bandai-namco", false);
    const PhaseSeries phases = contact_phases(sequence);
    for (const int foot : {3, 4}) {
      int touch_downs = 0;
      const double rate = step_rate(sequence, foot, &touch_downs);
      ASSERT_GE(touch_downs, 4) << name << " sensor " << foot;
      std::vector<double> frequencies, advances;
      for (int i = 30; i < sequence.num_frames() - 30; ++i) {
        frequencies.push_back(phases.frequency(i, foot));
        advances.push_back(phase_difference(phases.phase(i - 1, foot), phases.phase(i, foot)) *
                           sequence.fps());
      }
      EXPECT_NEAR(median(frequencies), rate, 0.1 * rate) << name << " sensor " << foot;
      // The phase advances at the fitted frequency.
      EXPECT_NEAR(median(advances), median(frequencies), 0.1 * rate) << name << " sensor " << foot;
    }
  }
}

TEST(ContactPhasesData, SensorsThatNeverTouchTheGroundAreSilent) {
  const char* name = "bandai-namco/dataset-1/data/dataset-1_walk_normal_001.bvh";
  MIB_REQUIRE_DATA(name);
  const MotionSequence sequence = build(read_bvh(test::data_path(name)), "bandai-namco", false);
  const PhaseSeries phases = contact_phases(sequence);
  EXPECT_TRUE(phases.phase.allFinite() && phases.frequency.allFinite() &&
              phases.amplitude.allFinite() && phases.offset.allFinite());
  for (const int sensor : {0, 1, 2}) {  // hips and hands while walking
    EXPECT_EQ(phases.amplitude.col(sensor).cwiseAbs().maxCoeff(), 0.0f) << sensor;
  }
  // Feet: amplitude = fitted wave (~1-2 after standardisation) x the swing's peak speed (m/s).
  for (const int sensor : {3, 4}) {
    EXPECT_GT(phases.amplitude(100, sensor), 1.0f) << sensor;
    EXPECT_LT(phases.amplitude(100, sensor), 20.0f) << sensor;
  }
}

}  // namespace
}  // namespace mib
