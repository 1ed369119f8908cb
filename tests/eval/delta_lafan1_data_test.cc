// The shipped residual interpolation model (models/lafan1.mibdelta) on the standard LaFAN1
// benchmark's validation subject (subject 4, 576 windows per length, the project's protocol;
// RESULTS.md section 0o): it must stay well ahead of interpolation at 15, 30 and 45 frames, mirror
// averaging must bring it closer still, and it arrives on the key exactly. Reads the data root
// (skips without it).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "mib/eval/baselines.h"
#include "mib/eval/delta_in_betweener.h"
#include "mib/eval/eval_clips.h"
#include "mib/eval/protocol.h"
#include "mib/offline/error.h"
#include "test_support.h"

namespace mib::eval {
namespace {

const std::string kModel = std::string(MIB_SOURCE_DIR) + "/models/lafan1.mibdelta";

TEST(DeltaLafan1, BeatsInterpolationOnTheValidationSubject) {
  MIB_REQUIRE_DATA("lafan1/full");
  std::vector<std::string> train_paths, test_paths;
  for (const std::string& path : expand_motion_inputs({mib::test::data_path("lafan1/full")})) {
    const std::string stem = std::filesystem::path(path).stem().string();
    (stem.ends_with("_subject4") ? test_paths : train_paths).push_back(path);
  }
  const std::vector<EvalClip> train = read_eval_clips(train_paths, 2);
  const std::vector<EvalClip> test = read_eval_clips(test_paths, 2);
  InterpolationBaseline interp;
  DeltaInBetweener delta(kModel);
  DeltaInBetweener mirrored(kModel, {}, true);
  EvalOptions options;
  options.protocol = Protocol::kLafan1;
  const EvalResults results = evaluate(train, test, {&interp, &delta, &mirrored}, options);
  std::map<std::string, const MethodResults*> by_name;
  for (const MethodResults& method : results.methods) by_name[method.name] = &method;
  const MethodResults& ours = *by_name.at("lafan1-delta");
  const MethodResults& averaged = *by_name.at("lafan1-delta-mirrored");
  const MethodResults& baseline = *by_name.at("interp");
  for (const int length : {5, 15, 30, 45}) {
    EXPECT_LT(averaged.overall.at(length).value("l2p"), ours.overall.at(length).value("l2p"))
        << length;
    EXPECT_LT(averaged.overall.at(length).value("l2q"), ours.overall.at(length).value("l2q"))
        << length;
  }
  // Measured in session 18 (the int8 ensemble of five, one pass: 0.502x / 0.528x / 0.572x;
  // mirror-averaged 0.495x / 0.524x / 0.569x): RESULTS.md section 0o. The bounds leave a few per
  // cent of room.
  const std::map<int, double> l2p_ratio_bound = {{15, 0.53}, {30, 0.56}, {45, 0.60}};
  for (const auto& [length, bound] : l2p_ratio_bound) {
    const double ratio =
        ours.overall.at(length).value("l2p") / baseline.overall.at(length).value("l2p");
    std::printf("L2P at %d frames: %.3fx interpolation (bound %.2fx)\n", length, ratio, bound);
    EXPECT_LT(ratio, bound) << length << " frames";
    EXPECT_LT(ours.overall.at(length).value("l2q"), baseline.overall.at(length).value("l2q"));
    EXPECT_EQ(ours.overall.at(length).windows, 576);
  }
}

TEST(DeltaLafan1, RefusesAnotherSkeletonByName) {
  DeltaInBetweener delta(kModel);
  const std::vector<EvalClip> walker =
      read_eval_clips({mib::test::fixture_path("eval/walker.bvh")}, 1);
  InBetweenBatch batch;
  batch.skeleton = &walker.front().clip.skeleton;
  InBetweenRequest request;
  request.context = std::span<const Pose>(walker.front().clip.frames.data(), 10);
  request.target = &walker.front().clip.frames[40];
  request.length = 30;
  batch.requests.push_back(request);
  std::vector<InBetweenAnswer> answers;
  try {
    delta.in_between(batch, &answers);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lafan1.mibdelta: not trained for this skeleton"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace mib::eval
