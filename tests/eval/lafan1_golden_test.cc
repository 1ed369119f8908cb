// The standard LaFAN1 benchmark reproduces the reference implementation's numbers
// (docs: benchmarks.md 1): training statistics from the lafan1/full files of subject1-3, the test
// set made of the subject4 files (576 windows), both baselines, 24 numbers to within 1e-4.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mib/eval/baselines.h"
#include "mib/eval/eval_clips.h"
#include "mib/eval/protocol.h"
#include "test_support.h"

namespace mib::eval {
namespace {

struct Golden {
  const char* method;
  const char* metric;
  double values[4];  // at 5, 15, 30, 45 frames
};

// benchmarks.md 1, "Golden numbers to test an implementation against".
constexpr Golden kGolden[] = {
    {"zerovel", "l2q", {0.440299, 0.896944, 1.283633, 1.544055}},
    {"zerovel", "l2p", {1.218221, 2.994923, 5.379334, 7.644269}},
    {"zerovel", "npss", {0.003580, 0.035985, 0.162094, 0.360919}},
    {"interp", "l2q", {0.164572, 0.471466, 0.766094, 0.979430}},
    {"interp", "l2p", {0.275555, 0.969830, 1.982454, 2.862789}},
    {"interp", "npss", {0.001556, 0.026599, 0.134807, 0.319237}},
};
constexpr int kLengths[] = {5, 15, 30, 45};

TEST(Lafan1Golden, BaselinesReproduceReferenceNumbers) {
  MIB_REQUIRE_DATA("lafan1/full");
  std::vector<std::string> train_paths;
  std::vector<std::string> test_paths;
  for (const std::string& path : expand_motion_inputs({mib::test::data_path("lafan1/full")})) {
    const std::string stem = std::filesystem::path(path).stem().string();
    if (stem.ends_with("_subject4")) {
      test_paths.push_back(path);
    } else {
      train_paths.push_back(path);
    }
  }
  const std::vector<EvalClip> train = read_eval_clips(train_paths, 2);
  const std::vector<EvalClip> test = read_eval_clips(test_paths, 2);

  InterpolationBaseline interp;
  ZeroVelocityBaseline zerovel;
  EvalOptions options;
  options.protocol = Protocol::kLafan1;
  const EvalResults results = evaluate(train, test, {&interp, &zerovel}, options);

  std::map<std::string, const MethodResults*> by_name;
  for (const MethodResults& method : results.methods) by_name[method.name] = &method;
  double max_deviation = 0.0;
  for (const Golden& golden : kGolden) {
    const MethodResults& method = *by_name.at(golden.method);
    for (int i = 0; i < 4; ++i) {
      const LengthScores& scores = method.overall.at(kLengths[i]);
      EXPECT_EQ(scores.windows, 576);
      const double value = scores.value(golden.metric);
      const double deviation = std::abs(value - golden.values[i]);
      max_deviation = std::max(max_deviation, std::isnan(value) ? 1e9 : deviation);
      EXPECT_NEAR(value, golden.values[i], 1e-4)
          << golden.method << " " << golden.metric << "@" << kLengths[i];
      std::printf("%-8s %-5s @%-2d  %.6f  golden %.6f  deviation %.2e\n", golden.method,
                  golden.metric, kLengths[i], value, golden.values[i], deviation);
    }
  }
  std::printf("max abs deviation from the golden numbers: %.3e\n", max_deviation);
}

}  // namespace
}  // namespace mib::eval
