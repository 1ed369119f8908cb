// Feature layout: the reference's block offsets and sizes, generic style counts, the variants
// without phases or goal outputs, and per-dimension labels.
#include "mib/core/feature_layout.h"

#include <gtest/gtest.h>

#include <set>

namespace mib {
namespace {

FeatureDims reference_dims(int styles) {
  FeatureDims d;
  d.joints = 22;
  d.contacts = 5;
  d.phase_channels = 5;
  d.styles = styles;
  return d;
}

void expect_block(const FeatureBlock& block, const char* name, int offset, int size) {
  EXPECT_STREQ(block.name, name);
  EXPECT_EQ(block.offset, offset) << name;
  EXPECT_EQ(block.size(), size) << name;
}

TEST(FeatureLayout, ReferenceSizesWithoutStyle) {
  const FeatureLayout layout(reference_dims(0));
  EXPECT_EQ(layout.input_size(), 784);
  EXPECT_EQ(layout.output_size(), 757);
  // Reference section 4.2: traj [0,91), posture [91,355), target [355,619), contacts [619,654),
  // phases [654,784).
  expect_block(layout.block(InputBlock::kTrajectory), "trajectory", 0, 91);
  expect_block(layout.block(InputBlock::kPosture), "posture", 91, 264);
  expect_block(layout.block(InputBlock::kTarget), "target", 355, 264);
  expect_block(layout.block(InputBlock::kContacts), "contacts", 619, 35);
  expect_block(layout.block(InputBlock::kPhases), "phases", 654, 130);
  // Section 4.3: root 0, target root 6, trajectory 12, target trajectory 48, posture 84, target
  // posture 348, contacts 612, phases 617.
  expect_block(layout.block(OutputBlock::kRoot), "root", 0, 6);
  expect_block(layout.block(OutputBlock::kGoalRoot), "goal_root", 6, 6);
  expect_block(layout.block(OutputBlock::kRootStyle), "root_style", 12, 0);
  expect_block(layout.block(OutputBlock::kTrajectory), "trajectory", 12, 36);
  expect_block(layout.block(OutputBlock::kGoalTrajectory), "goal_trajectory", 48, 36);
  expect_block(layout.block(OutputBlock::kPosture), "posture", 84, 264);
  expect_block(layout.block(OutputBlock::kGoalPosture), "goal_posture", 348, 264);
  expect_block(layout.block(OutputBlock::kContacts), "contacts", 612, 5);
  expect_block(layout.block(OutputBlock::kPhaseUpdate), "phase_update", 617, 140);
}

TEST(FeatureLayout, ReferenceSizesWithThreeStyles) {
  const FeatureLayout layout(reference_dims(3));
  EXPECT_EQ(layout.input_size(), 823);
  EXPECT_EQ(layout.output_size(), 778);
  expect_block(layout.block(InputBlock::kTrajectory), "trajectory", 0, 130);
  expect_block(layout.block(InputBlock::kPosture), "posture", 130, 264);
  expect_block(layout.block(InputBlock::kTarget), "target", 394, 264);
  expect_block(layout.block(InputBlock::kContacts), "contacts", 658, 35);
  // The training script's gating range 693..822 and main range 0..692.
  expect_block(layout.block(InputBlock::kPhases), "phases", 693, 130);
  expect_block(layout.block(OutputBlock::kRoot), "root", 0, 6);
  expect_block(layout.block(OutputBlock::kGoalRoot), "goal_root", 6, 6);
  expect_block(layout.block(OutputBlock::kRootStyle), "root_style", 12, 3);
  expect_block(layout.block(OutputBlock::kTrajectory), "trajectory", 15, 36);
  expect_block(layout.block(OutputBlock::kGoalTrajectory), "goal_trajectory", 51, 54);
  EXPECT_EQ(layout.block(OutputBlock::kGoalTrajectory).item_size, 9);
  expect_block(layout.block(OutputBlock::kPosture), "posture", 105, 264);
  expect_block(layout.block(OutputBlock::kGoalPosture), "goal_posture", 369, 264);
  expect_block(layout.block(OutputBlock::kContacts), "contacts", 633, 5);
  expect_block(layout.block(OutputBlock::kPhaseUpdate), "phase_update", 638, 140);
}

TEST(FeatureLayout, SizesFollowTheGeneralFormula) {
  // Reference quirk 8: main input = 7K + 3K[style] + 24J + 7C, gating = 2PK, output = 12 + S +
  // 72 + 6S + 24J + C + 28P, here for any S (K = 13).
  for (const int j : {1, 21, 22, 27}) {
    for (const int c : {0, 4, 5}) {
      for (const int p : {0, 5, 8}) {
        for (const int s : {0, 1, 3, 22}) {
          FeatureDims d;
          d.joints = j;
          d.contacts = c;
          d.phase_channels = p;
          d.styles = s;
          const FeatureLayout layout(d);
          EXPECT_EQ(layout.input_size(), 13 * (7 + s) + 24 * j + 7 * c + 26 * p);
          EXPECT_EQ(layout.output_size(), 12 + s + 72 + 6 * s + 24 * j + c + 28 * p);
          EXPECT_EQ(layout.block(InputBlock::kPhases).offset, 13 * (7 + s) + 24 * j + 7 * c);
          EXPECT_EQ(layout.block(InputBlock::kPhases).present(), p > 0);
        }
      }
    }
  }
}

TEST(FeatureLayout, BlocksTileTheVectorsInOrder) {
  for (const bool goal : {true, false}) {
    FeatureDims d = reference_dims(4);
    d.goal_outputs = goal;
    const FeatureLayout layout(d);
    int offset = 0;
    for (const FeatureBlock& b : layout.input_blocks()) {
      EXPECT_EQ(b.offset, offset) << b.name;
      offset = b.end();
    }
    EXPECT_EQ(offset, layout.input_size());
    offset = 0;
    for (const FeatureBlock& b : layout.output_blocks()) {
      EXPECT_EQ(b.offset, offset) << b.name;
      offset = b.end();
    }
    EXPECT_EQ(offset, layout.output_size());
  }
}

TEST(FeatureLayout, WithoutGoalOutputsTheKeyStylesMoveToTheEgoTrajectory) {
  FeatureDims d = reference_dims(3);
  d.goal_outputs = false;
  const FeatureLayout layout(d);
  EXPECT_FALSE(layout.block(OutputBlock::kGoalRoot).present());
  EXPECT_FALSE(layout.block(OutputBlock::kGoalTrajectory).present());
  EXPECT_FALSE(layout.block(OutputBlock::kGoalPosture).present());
  EXPECT_EQ(layout.key_style_block(), OutputBlock::kTrajectory);
  EXPECT_EQ(layout.block(OutputBlock::kTrajectory).item_size, 9);
  EXPECT_EQ(layout.output_size(), 6 + 3 + 6 * 9 + 264 + 5 + 140);
  EXPECT_EQ(layout.input_size(), 823);  // the input does not change
}

TEST(FeatureLayout, LabelsNameEveryDimensionOnce) {
  FeatureNames names;
  for (int j = 0; j < 22; ++j) names.bones.push_back(std::string(1, 'b') + std::to_string(j));
  names.bones[3] = "LeftFoot";
  names.contacts = {"Hips", "LeftHand", "RightHand", "LeftFoot", "RightFoot"};
  names.styles = {"Move", "Aiming", "Crouching"};
  const FeatureLayout layout(reference_dims(3));
  const std::vector<std::string> in = input_labels(layout, names);
  const std::vector<std::string> out = output_labels(layout, names);
  ASSERT_EQ(static_cast<int>(in.size()), layout.input_size());
  ASSERT_EQ(static_cast<int>(out.size()), layout.output_size());
  EXPECT_EQ(std::set<std::string>(in.begin(), in.end()).size(), in.size());
  EXPECT_EQ(std::set<std::string>(out.begin(), out.end()).size(), out.size());
  EXPECT_EQ(in[0], "traj[0].pos.x");
  EXPECT_EQ(in[1], "traj[0].pos.z");
  EXPECT_EQ(in[6], "traj[0].time");
  EXPECT_EQ(in[7], "traj[0].style[Move]");
  EXPECT_EQ(in[3 * 10 + 0], "traj[3].pos.x");
  EXPECT_EQ(in[130 + 3 * 12 + 5], "posture[LeftFoot].fwd.z");
  EXPECT_EQ(in[394 + 11], "target[b0].vel.z");
  EXPECT_EQ(in[658 + 6 * 5 + 3], "contacts[6][LeftFoot]");
  EXPECT_EQ(in[693], "phase[0][0].x");
  EXPECT_EQ(in.back(), "phase[12][4].y");
  EXPECT_EQ(out[0], "root.pos.x");
  EXPECT_EQ(out[6], "goal_root.pos.x");
  EXPECT_EQ(out[12], "root.style[Move]");
  EXPECT_EQ(out[15], "traj[7].pos.x");
  EXPECT_EQ(out[51], "goal_traj[7].pos.x");
  EXPECT_EQ(out[51 + 6], "goal_traj[7].style[Move]");
  EXPECT_EQ(out[105 + 3 * 12], "posture[LeftFoot].pos.x");
  EXPECT_EQ(out[369], "goal_posture[b0].pos.x");
  EXPECT_EQ(out[633 + 4], "contacts[RightFoot]");
  EXPECT_EQ(out[638], "phase_update[6][0].x");
  EXPECT_EQ(out.back(), "phase_update[12][4].freq");
}

TEST(FeatureLayout, LabelsFallBackToIndicesWithoutNames) {
  FeatureDims d;
  d.joints = 2;
  d.contacts = 1;
  d.styles = 2;
  const FeatureLayout layout(d);
  const std::vector<std::string> in = input_labels(layout, FeatureNames{});
  ASSERT_EQ(static_cast<int>(in.size()), layout.input_size());
  EXPECT_EQ(in[7], "traj[0].style[0]");
  EXPECT_EQ(in[13 * 9 + 12], "posture[1].pos.x");
  const std::vector<std::string> out = output_labels(layout, FeatureNames{});
  EXPECT_EQ(static_cast<int>(out.size()), layout.output_size());
  EXPECT_EQ(out.back(), "contacts[0]");
}

}  // namespace
}  // namespace mib
