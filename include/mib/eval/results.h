// The numbers an evaluation produces: per method, per transition length (and per motion class),
// a running mean for each metric, plus what the run was made of. Written out by results_json.h
// and report.h.
//
// Metric keys are the JSON keys: "l2q", "l2p", "npss" (both protocols) and, for the long protocol,
// "foot_skate", "foot_penetration", "joint_updates" (each with a "*_ground_truth" twin that
// measures the ground truth the same way: the same for every method, a reference, not a score),
// "reach_cm", "reach_deg".
#ifndef MIB_EVAL_RESULTS_H_
#define MIB_EVAL_RESULTS_H_

#include <map>
#include <string>
#include <vector>

#include "mib/eval/metrics.h"

namespace mib::eval {

struct MetricInfo {
  std::string key;           // "l2q"
  std::string title;         // "L2Q"
  std::string unit;          // "" or "cm/frame", "deg/s", ...
  std::string ground_truth;  // key of the ground-truth twin, or ""
  int decimals = 3;          // for tables
};

// Every metric the harness knows, in report order (ground-truth twins are not listed).
const std::vector<MetricInfo>& metric_infos();
// Null if the key is unknown.
const MetricInfo* find_metric(const std::string& key);

struct LengthScores {
  long long windows = 0;
  std::map<std::string, MeanAccumulator> metrics;

  // The mean of `key`; NaN when absent or empty.
  double value(const std::string& key) const;
};

using ScoresByLength = std::map<int, LengthScores>;  // transition length (frames) -> scores

struct MethodResults {
  std::string name;          // "interp"
  std::string display_name;  // "interpolation"
  ScoresByLength overall;
  std::map<std::string, ScoresByLength> by_class;  // motion class -> scores; unlabelled files: none
};

struct DataSummary {
  int files = 0;
  long long frames = 0;
  long long windows = 0;  // training: statistics windows; test: all lengths together
};

struct EvalResults {
  std::string protocol;              // "lafan1" or "long"
  std::vector<int> lengths;          // transition lengths, in frames
  std::vector<std::string> metrics;  // the reported keys, in order, without ground-truth twins
  std::vector<MethodResults> methods;
  DataSummary train, test;
  double frame_rate = 30.0;
  std::string skeleton;            // e.g. "22 joints, root Hips"
  std::vector<std::string> notes;  // how this run settled the protocol's details
  double seconds = 0.0;            // wall time of the evaluation (reading excluded)
};

}  // namespace mib::eval

#endif  // MIB_EVAL_RESULTS_H_
