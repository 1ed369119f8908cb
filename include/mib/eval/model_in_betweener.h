// A trained model as an evaluation method: each request is in-betweened by the runtime
// controller (mib/runtime/controller.h) from its context frames to its target, knowing the
// transition length and nothing of the ground truth in between.
//
// The context frames become a motion sequence of the model's character (the same path as
// training: units, roots, contacts), the controller starts at the last context frame (the
// earlier ones bootstrap the phases) and steps n + 1 frames to the target; the n frames before
// the target are returned, and the controller's arrival pose (before it was set to the key) is the
// answer's arrival. The target's bone velocities are unknown to the benchmark and are
// given as zero. Requests run in parallel on `threads` threads, one controller each.
#ifndef MIB_EVAL_MODEL_IN_BETWEENER_H_
#define MIB_EVAL_MODEL_IN_BETWEENER_H_

#include <atomic>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "mib/eval/in_betweener.h"
#include "mib/runtime/controller.h"
#include "mib/runtime/model.h"

namespace mib::eval {

// The foot IK variants of the ablation (`mib eval --foot-ik`, runtime/foot_ik.h): none; ankles
// locked from the predicted contacts (the reference's post-processing); also the planted foot's
// rotation held (the runtime's default); also toe tips near the floor planted.
// kToes plants the toes on the pose the network reads next frame, kOutputToes on the output alone
// (ControllerOptions::toe_plant_feedback).
enum class FootIkMode { kOff, kAnkles, kFeet, kToes, kOutputToes };
// "off", "ankles", "feet", "toes", "output-toes"
const char* foot_ik_mode_name(FootIkMode mode);
// False for a name that is none of those.
bool parse_foot_ik_mode(std::string_view name, FootIkMode* mode);
// Sets the controller's foot IK options to `mode` (the runtime's defaults for kFeet).
void set_foot_ik_mode(FootIkMode mode, ControllerOptions* options);
FootIkMode foot_ik_mode(const ControllerOptions& options);

// The names models are reported under (JSON keys, report rows): each file's stem, or where two
// files share a stem, "<folder>-<stem>" for each of them ("lafan1-long-lafan1" beside
// "lafan1-jitter-lafan1"), so their results are never mixed up. Throws mib::Error naming both
// files when even that is the same (one file given twice).
std::vector<std::string> model_names(const std::vector<std::string>& paths);

class ModelInBetweener : public InBetweener {
 public:
  // Throws mib::Error when the file cannot be read. With `ground_truth_path` the controller
  // follows the window's true root path as a user's path (with options.trajectory_control as
  // tau), the setting of the paper's trajectory-control ablation (Table 4). `name` is the
  // model's in reports (empty: the file's stem); variants add their settings to it.
  ModelInBetweener(const std::string& path, ControllerOptions options = {}, int threads = 2,
                   bool ground_truth_path = false, const std::string& name = {});

  std::string name() const override { return name_; }
  std::string display_name() const override { return display_name_; }
  void in_between(const InBetweenBatch& batch, std::vector<InBetweenAnswer>* out) override;

  const RuntimeModel& model() const { return model_; }
  const ControllerOptions& options() const { return options_; }
  // Over every call so far: the frames stepped, and those on which the model diverged and the
  // runtime replaced its output (InBetweeningController::diverged_frames()).
  long long frames_stepped() const { return frames_stepped_; }
  long long diverged_frames() const { return diverged_frames_; }

 private:
  RuntimeModel model_;
  ControllerOptions options_;
  int threads_;
  bool ground_truth_path_;
  std::string name_, display_name_;
  std::atomic<long long> frames_stepped_{0};
  std::atomic<long long> diverged_frames_{0};
};

}  // namespace mib::eval

#endif  // MIB_EVAL_MODEL_IN_BETWEENER_H_
