// JSON and markdown/SVG output of an evaluation.
#include "mib/eval/report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "mib/eval/baselines.h"
#include "mib/eval/progress.h"
#include "mib/eval/protocol.h"
#include "mib/eval/results_json.h"
#include "mib/eval/svg_plot.h"
#include "mib/offline/file_util.h"
#include "mib/offline/profile_io.h"
#include "test_support.h"

namespace mib::eval {
namespace {

EvalResults walker_results(bool both, Protocol protocol = Protocol::kLong) {
  const std::vector<EvalClip> clips =
      read_eval_clips({mib::test::fixture_path("eval/walker.bvh")}, 1);
  static InterpolationBaseline interp;
  static ZeroVelocityBaseline zerovel;
  EvalOptions options;
  options.protocol = protocol;
  if (protocol == Protocol::kLong) {
    options.lengths = {30, 60};
    options.profile = read_profile(mib::test::fixture_path("eval/walker_profile.json"));
  }
  std::vector<InBetweener*> methods = {&interp};
  if (both) methods.push_back(&zerovel);
  EvalResults results = evaluate(clips, clips, methods, options);
  // A class, as a labelled data set would give.
  for (MethodResults& method : results.methods) method.by_class["walk"] = method.overall;
  return results;
}

TEST(ResultsJson, MethodsKeyedByLength) {
  const nlohmann::json json = nlohmann::json::parse(format_results_json(walker_results(true)));
  EXPECT_EQ(json["protocol"], "long");
  EXPECT_FALSE(json.contains("l2q"));  // two methods: only under "methods"
  const nlohmann::json& interp = json["methods"]["interp"];
  EXPECT_EQ(interp["display_name"], "interpolation");
  for (const char* key : {"l2q", "l2p", "npss", "foot_skate", "foot_skate_ground_truth",
                          "joint_updates", "joint_updates_ground_truth", "reach_cm", "reach_deg"}) {
    ASSERT_TRUE(interp.contains(key)) << key;
    EXPECT_TRUE(interp[key].contains("30")) << key;
    EXPECT_TRUE(interp[key].contains("60")) << key;
  }
  EXPECT_EQ(interp["windows"]["30"], 3);
  EXPECT_NEAR(json["methods"]["zerovel"]["reach_cm"]["30"].get<double>(), 31.0, 1e-6);
  EXPECT_TRUE(interp["classes"]["walk"].contains("l2p"));
}

TEST(ResultsJson, SingleMethodAlsoAtTopLevel) {
  const nlohmann::json json =
      nlohmann::json::parse(format_results_json(walker_results(false, Protocol::kLafan1)));
  EXPECT_EQ(json["method"], "interp");
  EXPECT_EQ(json["windows"]["5"], 3);
  EXPECT_TRUE(json["l2q"].contains("45"));
  EXPECT_FALSE(json.contains("foot_skate"));
}

TEST(Report, MarkdownWithFiguresBesideIt) {
  const std::filesystem::path folder =
      std::filesystem::temp_directory_path() / "mib_eval_report_test";
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  const EvalResults results = walker_results(true);
  ReportOptions options;
  options.command = "mib eval --protocol long ...";
  const std::vector<std::string> written =
      write_report(results, (folder / "run.md").string(), options);
  EXPECT_EQ(written.size(), 1u + 2u * results.metrics.size());
  for (const std::string& path : written) EXPECT_TRUE(std::filesystem::exists(path)) << path;
  const std::string md = read_file((folder / "run.md").string());
  EXPECT_NE(md.find("| interpolation |"), std::string::npos);
  EXPECT_NE(md.find("*ground truth*"), std::string::npos);
  EXPECT_NE(md.find("![L2P against transition length](run-l2p.svg)"), std::string::npos);
  EXPECT_NE(md.find("## Per class, at 30 frames"), std::string::npos);
  EXPECT_NE(md.find("mib eval --protocol long ..."), std::string::npos);
  const std::string svg = read_file((folder / "run-classes-l2p.svg").string());
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  std::filesystem::remove_all(folder);
}

TEST(SvgPlot, ChartsEscapeTextAndSkipMissingValues) {
  const std::string line =
      line_chart_svg("a < b", "x", "y", {LineSeries{"m&m", {1, 2, 3}, {1.0, NAN, 3.0}, false}});
  EXPECT_NE(line.find("a &lt; b"), std::string::npos);
  EXPECT_NE(line.find("m&amp;m"), std::string::npos);
  EXPECT_EQ(line.find("nan"), std::string::npos);
  const std::string bars = bar_chart_svg("t", "y", {"a", "b"}, {BarGroup{"walk", {1.0, NAN}}});
  EXPECT_NE(bars.find("<rect x="), std::string::npos);
  EXPECT_EQ(bars.find("nan"), std::string::npos);
}

TEST(SvgPlot, NiceTicks) {
  EXPECT_EQ(nice_ticks(0.0, 7.6), (std::vector<double>{0, 2, 4, 6, 8}));
  const std::vector<double> ticks = nice_ticks(0.0, 0.36);
  ASSERT_EQ(ticks.size(), 5u);
  EXPECT_NEAR(ticks[3], 0.3, 1e-12);
  EXPECT_NEAR(ticks[4], 0.4, 1e-12);
  EXPECT_EQ(nice_ticks(0.0, 8.0).back(), 8.0);
}

TEST(Progress, DurationsReadEasily) {
  EXPECT_EQ(format_duration(5.4), "5s");
  EXPECT_EQ(format_duration(65), "1m05s");
  EXPECT_EQ(format_duration(3720), "1h02m");
  EXPECT_EQ(format_duration(NAN), "?");
}

}  // namespace
}  // namespace mib::eval
