#include "mib/eval/report.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "mib/eval/svg_plot.h"
#include "mib/offline/file_util.h"

namespace mib::eval {
namespace {

std::string cell(double value, int decimals) {
  if (!std::isfinite(value)) return "-";
  return fmt::format("{:.{}f}", value, decimals);
}

std::string metric_heading(const MetricInfo& info) {
  return info.unit.empty() ? info.title : info.title + " (" + info.unit + ")";
}

const MetricInfo& info_for(const std::string& key) {
  static const MetricInfo unknown{"", "?", "", "", 3};
  const MetricInfo* info = find_metric(key);
  return info != nullptr ? *info : unknown;
}

// The ground truth's value of a twin metric: the same for every method, so the first one's.
double ground_truth_value(const EvalResults& results, const MetricInfo& info, int length) {
  if (info.ground_truth.empty() || results.methods.empty()) return NAN;
  const auto& overall = results.methods.front().overall;
  const auto found = overall.find(length);
  return found == overall.end() ? NAN : found->second.value(info.ground_truth);
}

std::vector<std::string> class_labels(const EvalResults& results) {
  std::vector<std::string> labels;
  for (const MethodResults& method : results.methods) {
    for (const auto& [label, scores] : method.by_class) {
      if (std::find(labels.begin(), labels.end(), label) == labels.end()) labels.push_back(label);
    }
  }
  std::sort(labels.begin(), labels.end());
  return labels;
}

double class_value(const MethodResults& method, const std::string& label, int length,
                   const std::string& key) {
  const auto by_class = method.by_class.find(label);
  if (by_class == method.by_class.end()) return NAN;
  const auto scores = by_class->second.find(length);
  return scores == by_class->second.end() ? NAN : scores->second.value(key);
}

long long class_windows(const EvalResults& results, const std::string& label, int length) {
  if (results.methods.empty()) return 0;
  const auto& by_class = results.methods.front().by_class;
  const auto found = by_class.find(label);
  if (found == by_class.end()) return 0;
  const auto scores = found->second.find(length);
  return scores == found->second.end() ? 0 : scores->second.windows;
}

std::string line_figure(const EvalResults& results, const MetricInfo& info) {
  std::vector<LineSeries> series;
  for (const MethodResults& method : results.methods) {
    LineSeries s;
    s.name = method.display_name;
    for (const int length : results.lengths) {
      s.x.push_back(length);
      const auto found = method.overall.find(length);
      s.y.push_back(found == method.overall.end() ? NAN : found->second.value(info.key));
    }
    series.push_back(std::move(s));
  }
  if (!info.ground_truth.empty()) {
    LineSeries truth{"ground truth", {}, {}, true};
    for (const int length : results.lengths) {
      truth.x.push_back(length);
      truth.y.push_back(ground_truth_value(results, info, length));
    }
    series.push_back(std::move(truth));
  }
  return line_chart_svg(
      fmt::format("{} against transition length ({} protocol)", info.title, results.protocol),
      "transition length (frames)", metric_heading(info), series);
}

std::string class_figure(const EvalResults& results, const MetricInfo& info, int length) {
  std::vector<std::string> names;
  for (const MethodResults& method : results.methods) names.push_back(method.display_name);
  if (!info.ground_truth.empty()) names.push_back("ground truth");
  std::vector<BarGroup> groups;
  for (const std::string& label : class_labels(results)) {
    BarGroup group{label, {}};
    for (const MethodResults& method : results.methods) {
      group.values.push_back(class_value(method, label, length, info.key));
    }
    if (!info.ground_truth.empty() && !results.methods.empty()) {
      group.values.push_back(
          class_value(results.methods.front(), label, length, info.ground_truth));
    }
    groups.push_back(std::move(group));
  }
  return bar_chart_svg(fmt::format("{} per class at {} frames", info.title, length),
                       metric_heading(info), names, groups);
}

}  // namespace

int class_breakdown_length(const EvalResults& results, const ReportOptions& options) {
  if (options.class_length > 0) return options.class_length;
  if (std::find(results.lengths.begin(), results.lengths.end(), 30) != results.lengths.end()) {
    return 30;
  }
  return results.lengths.empty()
             ? 0
             : *std::max_element(results.lengths.begin(), results.lengths.end());
}

std::string format_report_markdown(const EvalResults& results, const std::string& figure_stem,
                                   const ReportOptions& options) {
  std::string md = fmt::format("# Evaluation: {} protocol\n\n", results.protocol);
  if (!options.command.empty())
    md += fmt::format("Produced by\n\n```\n{}\n```\n\n", options.command);
  md += fmt::format(
      "- test: {} files, {} frames, {} windows over all lengths\n"
      "- training statistics: {} files, {} frames, {} windows\n"
      "- skeleton: {}, {:.4g} fps; transition lengths in frames: ",
      results.test.files, results.test.frames, results.test.windows, results.train.files,
      results.train.frames, results.train.windows, results.skeleton, results.frame_rate);
  for (size_t i = 0; i < results.lengths.size(); ++i) {
    md += fmt::format("{}{}", i == 0 ? "" : ", ", results.lengths[i]);
  }
  md += fmt::format("\n- evaluation time: {:.1f} s (reading files excluded)\n", results.seconds);
  for (const std::string& note : results.notes) md += "- " + note + "\n";
  md +=
      "\nLower is better for every metric except angular joint updates, which should be close to "
      "the ground truth's (lower means over-smoothed).\n";

  md += "\n## Results\n";
  for (const std::string& key : results.metrics) {
    const MetricInfo& info = info_for(key);
    md += fmt::format("\n### {}\n\n| method |", metric_heading(info));
    for (const int length : results.lengths) md += fmt::format(" {} |", length);
    md += "\n|---|";
    for (size_t i = 0; i < results.lengths.size(); ++i) md += "---:|";
    md += "\n";
    for (const MethodResults& method : results.methods) {
      md += fmt::format("| {} |", method.display_name);
      for (const int length : results.lengths) {
        const auto found = method.overall.find(length);
        md += fmt::format(" {} |",
                          cell(found == method.overall.end() ? NAN : found->second.value(key),
                               info.decimals + 1));
      }
      md += "\n";
    }
    if (!info.ground_truth.empty()) {
      md += "| *ground truth* |";
      for (const int length : results.lengths) {
        md += fmt::format(" *{}* |",
                          cell(ground_truth_value(results, info, length), info.decimals + 1));
      }
      md += "\n";
    }
    md +=
        fmt::format("\n![{} against transition length]({}-{}.svg)\n", info.title, figure_stem, key);
  }
  md += "\n| windows |";
  for (const int length : results.lengths) md += fmt::format(" {} |", length);
  md += "\n|---|";
  for (size_t i = 0; i < results.lengths.size(); ++i) md += "---:|";
  md += "\n| count |";
  for (const int length : results.lengths) {
    const auto& overall =
        results.methods.empty() ? ScoresByLength{} : results.methods.front().overall;
    const auto found = overall.find(length);
    md += fmt::format(" {} |", found == overall.end() ? 0 : found->second.windows);
  }
  md += "\n";

  const std::vector<std::string> labels = class_labels(results);
  if (!labels.empty()) {
    const int length = class_breakdown_length(results, options);
    md += fmt::format(
        "\n## Per class, at {} frames\n\nClasses come from the file names (Bandai Namco "
        "content, LaFAN1 theme).\n",
        length);
    for (const std::string& key : results.metrics) {
      const MetricInfo& info = info_for(key);
      md += fmt::format("\n### {}\n\n| class | windows |", metric_heading(info));
      for (const MethodResults& method : results.methods)
        md += fmt::format(" {} |", method.display_name);
      if (!info.ground_truth.empty()) md += " *ground truth* |";
      md += "\n|---|---:|";
      for (size_t i = 0; i < results.methods.size() + (info.ground_truth.empty() ? 0 : 1); ++i)
        md += "---:|";
      md += "\n";
      for (const std::string& label : labels) {
        md += fmt::format("| {} | {} |", label, class_windows(results, label, length));
        for (const MethodResults& method : results.methods) {
          md += fmt::format(" {} |",
                            cell(class_value(method, label, length, key), info.decimals + 1));
        }
        if (!info.ground_truth.empty() && !results.methods.empty()) {
          md += fmt::format(" *{}* |", cell(class_value(results.methods.front(), label, length,
                                                        info.ground_truth),
                                            info.decimals + 1));
        }
        md += "\n";
      }
      md += fmt::format("\n![{} per class]({}-classes-{}.svg)\n", info.title, figure_stem, key);
    }
  }
  return md;
}

std::vector<std::string> write_report(const EvalResults& results, const std::string& path,
                                      const ReportOptions& options) {
  const std::filesystem::path report(path);
  const std::string stem = report.stem().string();
  const std::filesystem::path folder = report.parent_path();
  auto beside = [&](const std::string& name) { return (folder / name).string(); };
  std::vector<std::string> written = {path};
  write_file_atomically(path, format_report_markdown(results, stem, options));
  const bool classes = !class_labels(results).empty();
  const int length = class_breakdown_length(results, options);
  for (const std::string& key : results.metrics) {
    const MetricInfo& info = info_for(key);
    written.push_back(beside(stem + "-" + key + ".svg"));
    write_file_atomically(written.back(), line_figure(results, info));
    if (classes) {
      written.push_back(beside(stem + "-classes-" + key + ".svg"));
      write_file_atomically(written.back(), class_figure(results, info, length));
    }
  }
  return written;
}

}  // namespace mib::eval
