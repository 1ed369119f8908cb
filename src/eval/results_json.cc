#include "mib/eval/results_json.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "mib/offline/file_util.h"

namespace mib::eval {
namespace {

using nlohmann::ordered_json;

// Every metric key present in the scores, in report order with each ground-truth twin after its
// metric.
std::vector<std::string> keys_in_order(const EvalResults& results) {
  std::vector<std::string> keys;
  for (const std::string& key : results.metrics) {
    keys.push_back(key);
    const MetricInfo* info = find_metric(key);
    if (info != nullptr && !info->ground_truth.empty()) keys.push_back(info->ground_truth);
  }
  return keys;
}

ordered_json number(double value) {
  if (!std::isfinite(value)) return nullptr;
  return value;
}

ordered_json scores_json(const EvalResults& results, const ScoresByLength& scores) {
  ordered_json out = ordered_json::object();
  for (const std::string& key : keys_in_order(results)) {
    ordered_json by_length = ordered_json::object();
    for (const auto& [length, length_scores] : scores) {
      by_length[std::to_string(length)] = number(length_scores.value(key));
    }
    out[key] = by_length;
  }
  ordered_json windows = ordered_json::object();
  for (const auto& [length, length_scores] : scores) {
    windows[std::to_string(length)] = length_scores.windows;
  }
  out["windows"] = windows;
  return out;
}

ordered_json method_json(const EvalResults& results, const MethodResults& method) {
  ordered_json out = {{"display_name", method.display_name}};
  out.update(scores_json(results, method.overall));
  ordered_json classes = ordered_json::object();
  for (const auto& [label, scores] : method.by_class) classes[label] = scores_json(results, scores);
  out["classes"] = classes;
  return out;
}

ordered_json summary_json(const DataSummary& summary) {
  return {{"files", summary.files}, {"frames", summary.frames}, {"windows", summary.windows}};
}

}  // namespace

std::string format_results_json(const EvalResults& results) {
  ordered_json out;
  out["protocol"] = results.protocol;
  out["lengths"] = results.lengths;
  out["frame_rate"] = results.frame_rate;
  out["skeleton"] = results.skeleton;
  out["train"] = summary_json(results.train);
  out["test"] = summary_json(results.test);
  out["notes"] = results.notes;
  out["seconds"] = results.seconds;
  ordered_json methods = ordered_json::object();
  for (const MethodResults& method : results.methods) {
    methods[method.name] = method_json(results, method);
  }
  out["methods"] = methods;
  if (results.methods.size() == 1) {
    ordered_json single = method_json(results, results.methods.front());
    single.erase("display_name");
    out["method"] = results.methods.front().name;
    out.update(single);
  }
  return out.dump(2) + "\n";
}

void write_results_json(const EvalResults& results, const std::string& path) {
  write_file_atomically(path, format_results_json(results));
}

}  // namespace mib::eval
