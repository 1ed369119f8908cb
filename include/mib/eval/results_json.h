// JSON output of an evaluation, for scripts and for comparing runs.
//
//   {
//     "protocol": "lafan1", "lengths": [5, 15, 30, 45], "frame_rate": 30, "skeleton": "...",
//     "train": {"files": 19, "frames": ..., "windows": ...}, "test": {...}, "notes": [...],
//     "seconds": 0.8,
//     "methods": {
//       "interp": {
//         "display_name": "interpolation",
//         "l2q": {"5": 0.1646, "15": ...}, "l2p": {...}, "npss": {...},
//         "windows": {"5": 576, ...},
//         (long protocol) "foot_skate", "foot_skate_ground_truth", "foot_penetration",
//           "foot_penetration_ground_truth", "joint_updates",
//           "joint_updates_ground_truth", "reach_cm", "reach_deg" (before any final
//           correction): each {"30": ..., ...},
//         "classes": {"walk": {"l2q": {...}, ..., "windows": {...}}, ...}
//       }, ...
//     }
//   }
// With a single method, its entries (l2q, l2p, ..., classes) are also at the top level, so that
// `jq .l2p."30"` works on a one-method run. A metric without data (NaN) is written as null.
#ifndef MIB_EVAL_RESULTS_JSON_H_
#define MIB_EVAL_RESULTS_JSON_H_

#include <string>

#include "mib/eval/results.h"

namespace mib::eval {

std::string format_results_json(const EvalResults& results);

// Atomic (temporary file + rename); throws mib::Error on failure.
void write_results_json(const EvalResults& results, const std::string& path);

}  // namespace mib::eval

#endif  // MIB_EVAL_RESULTS_JSON_H_
