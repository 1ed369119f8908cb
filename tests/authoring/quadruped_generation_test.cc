// The dog through the same code as the biped (issue: nothing assumes a biped or 30 Hz): the shipped
// MANN dog model in-betweens a walk into a canter at 60 Hz from clips of the data root.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "mib/authoring/keys_generation.h"
#include "test_support.h"

namespace mib {
namespace {

TEST(QuadrupedGeneration, WalkIntoACanterAtSixtyHertz) {
  MIB_REQUIRE_DATA("mann-dog/D1_010_KAN01_003.bvh");
  RuntimeModel model;
  std::string error;
  ASSERT_TRUE(read_model(std::string(MIB_SOURCE_DIR) + "/models/mann-dog.mib", &model, &error))
      << error;
  ASSERT_EQ(model.profile.frame_rate, 60.0);
  ASSERT_EQ(model.profile.contacts.size(), 4u);  // four paws

  KeysFile plan;
  plan.start = {test::data_path("mann-dog/D1_007_KAN01_001.bvh"), 300, false};
  KeySpec canter;
  canter.pose = {test::data_path("mann-dog/D1_010_KAN01_003.bvh"), 120, false};
  canter.time_s = 1.5;
  canter.place = Placement{0.0, 3.0, 0.0, true};
  plan.keys = {canter};
  ClipFrameCache clips(model);
  const KeysGeneration out = generate_from_keys(model, plan, {}, &clips);

  ASSERT_EQ(out.generated_steps, 90);  // 1.5 s at 60 Hz
  EXPECT_NEAR(out.clip.fps(), 60.0, 1e-9);
  ASSERT_EQ(out.clip.num_frames(), out.context_frames + 91);
  const int hips = out.skeleton_metres.find(model.profile.root_bone);
  ASSERT_GE(hips, 0);
  for (const GlobalPose& frame : out.world_frames) {
    for (const Vec3& p : frame.positions) ASSERT_TRUE(p.allFinite());
  }
  const Vec3 start = out.world_frames[static_cast<size_t>(out.context_frames)].positions[hips];
  const Vec3 end = out.world_frames.back().positions[hips];
  EXPECT_NEAR(std::hypot(end.x() - start.x(), end.z() - start.z()), 3.0, 0.3);
  // A gait: every paw is planted at some frame and lifted at another.
  for (size_t c = 0; c < 4; ++c) {
    int planted = 0, lifted = 0;
    for (size_t f = static_cast<size_t>(out.context_frames) + 1; f < out.contacts.size(); ++f) {
      (out.contacts[f][c] > 0.5f ? planted : lifted)++;
    }
    EXPECT_GT(planted, 0) << "paw " << c;
    EXPECT_GT(lifted, 0) << "paw " << c;
  }
  ASSERT_EQ(out.reach.size(), 1u);
  EXPECT_LT(out.reach[0].position_m, 0.5);
}

}  // namespace
}  // namespace mib
