#include "mib/eval/model_in_betweener.h"

#include <fmt/core.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <mutex>
#include <thread>

#include "mib/core/motion_sequence.h"
#include "mib/eval/quaternion_signs.h"
#include "mib/offline/error.h"

namespace mib::eval {
namespace {

// A clip of the model's skeleton (file units) with these frames.
Clip make_clip(const Skeleton& skeleton, double frame_time, std::span<const Pose> frames) {
  Clip clip;
  clip.skeleton = skeleton;
  clip.frame_time = frame_time;
  clip.frames.assign(frames.begin(), frames.end());
  return clip;
}

}  // namespace

const char* foot_ik_mode_name(FootIkMode mode) {
  switch (mode) {
    case FootIkMode::kOff:
      return "off";
    case FootIkMode::kAnkles:
      return "ankles";
    case FootIkMode::kFeet:
      return "feet";
    case FootIkMode::kToes:
      return "toes";
    case FootIkMode::kOutputToes:
      break;
  }
  return "output-toes";
}

bool parse_foot_ik_mode(std::string_view name, FootIkMode* mode) {
  for (const FootIkMode m : {FootIkMode::kOff, FootIkMode::kAnkles, FootIkMode::kFeet,
                             FootIkMode::kToes, FootIkMode::kOutputToes}) {
    if (name == foot_ik_mode_name(m)) {
      *mode = m;
      return true;
    }
  }
  return false;
}

void set_foot_ik_mode(FootIkMode mode, ControllerOptions* options) {
  options->foot_ik = mode != FootIkMode::kOff;
  const bool toes = mode == FootIkMode::kToes || mode == FootIkMode::kOutputToes;
  options->hold_foot_rotation = mode == FootIkMode::kFeet || toes;
  options->toe_plant_height = toes ? kToePlantHeight : 0.0;
  options->toe_plant_feedback = mode != FootIkMode::kOutputToes;
}

FootIkMode foot_ik_mode(const ControllerOptions& options) {
  if (!options.foot_ik) return FootIkMode::kOff;
  if (!options.hold_foot_rotation) return FootIkMode::kAnkles;
  if (options.toe_plant_height <= 0.0) return FootIkMode::kFeet;
  return options.toe_plant_feedback ? FootIkMode::kToes : FootIkMode::kOutputToes;
}

std::vector<std::string> model_names(const std::vector<std::string>& paths) {
  auto stem = [](const std::string& path) { return std::filesystem::path(path).stem().string(); };
  std::vector<std::string> names;
  for (const std::string& path : paths) {
    const bool shared = std::count_if(paths.begin(), paths.end(), [&](const std::string& other) {
                          return stem(other) == stem(path);
                        }) > 1;
    const std::string folder =
        std::filesystem::path(path).lexically_normal().parent_path().filename().string();
    names.push_back(shared && !folder.empty() ? folder + "-" + stem(path) : stem(path));
  }
  for (size_t i = 0; i < names.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (names[i] == names[j]) {
        throw Error(
            fmt::format("--model {} and --model {} would both be reported as \"{}\" (the same file "
                        "twice, or files of the same name in folders of the same name): rename one",
                        paths[j], paths[i], names[i]));
      }
    }
  }
  return names;
}

ModelInBetweener::ModelInBetweener(const std::string& path, ControllerOptions options, int threads,
                                   bool ground_truth_path, const std::string& name)
    : options_(options), threads_(std::max(1, threads)), ground_truth_path_(ground_truth_path) {
  std::string error;
  if (!read_model(path, &model_, &error)) throw Error(error);
  name_ = name.empty() ? std::filesystem::path(path).stem().string() : name;
  display_name_ = "model " + name_;
  // Variants of one model get names of their own (JSON keys, report rows).
  std::vector<std::string> notes;
  if (!options_.bidirectional) {
    name_ += "-ego";
    notes.push_back("ego-centric only");
  }
  if (ground_truth_path_) {
    name_ += "-truepath";
    notes.push_back("true path");
  }
  if (ground_truth_path_ || options_.trajectory_control != ControllerOptions{}.trajectory_control) {
    name_ += fmt::format("-tau{:g}", options_.trajectory_control);
    notes.push_back(fmt::format("tau {:g}", options_.trajectory_control));
  }
  if (const FootIkMode mode = foot_ik_mode(options_); mode != FootIkMode::kFeet) {
    name_ += fmt::format("-ik-{}", foot_ik_mode_name(mode));
    notes.push_back(fmt::format("foot IK {}", foot_ik_mode_name(mode)));
  }
  if (options_.inertialization != ControllerOptions{}.inertialization) {
    name_ += fmt::format("-in{:g}", options_.inertialization);
    notes.push_back(fmt::format("inertialization {:g} s", options_.inertialization));
  }
  if (options_.foot_touchdown_speed[0] != ControllerOptions{}.foot_touchdown_speed[0] ||
      options_.foot_touchdown_speed[1] != ControllerOptions{}.foot_touchdown_speed[1]) {
    name_ += fmt::format("-td{:g}", options_.foot_touchdown_speed[0]);
    notes.push_back(options_.foot_touchdown_speed[1] <= 0.0
                        ? std::string("no touchdown speed")
                        : fmt::format("touchdown {:g}-{:g} m/s", options_.foot_touchdown_speed[0],
                                      options_.foot_touchdown_speed[1]));
  }
  if (!options_.keep_toes_above_floor && options_.foot_ik) {
    name_ += "-no-toe-floor";
    notes.push_back("toes may sink below the floor");
  }
  if (!options_.blend_feet_in_air && options_.foot_ik) {
    name_ += "-no-feet-blend";
    notes.push_back("planted feet blended into the key");
  }
  if (options_.foot_release != ControllerOptions{}.foot_release && options_.foot_ik) {
    name_ += fmt::format("-release{:g}", options_.foot_release);
    notes.push_back(options_.foot_release <= 0.0
                        ? std::string("feet held up to the key")
                        : fmt::format("feet let go over the last {:g}", options_.foot_release));
  }
  if (!options_.plant_feet_over_segment && options_.foot_ik) {
    name_ += "-no-plants";
    notes.push_back("feet not planted over each segment");
  }
  if (options_.spread_arrival_error) {
    name_ += "-spread";
    notes.push_back("arrival error spread over the segment");
  }
  for (size_t i = 0; i < notes.size(); ++i) {
    display_name_ += (i == 0 ? " (" : ", ") + notes[i] + (i + 1 == notes.size() ? ")" : "");
  }
}

void ModelInBetweener::in_between(const InBetweenBatch& batch, std::vector<InBetweenAnswer>* out) {
  if (const std::string problem = skeleton_mismatch(model_, *batch.skeleton, 0.05);
      !problem.empty()) {
    throw Error(
        fmt::format("model {}: the evaluation's skeleton is not the model's ({})", name_, problem));
  }
  out->assign(batch.requests.size(), {});
  std::vector<int> parents;
  for (const Joint& joint : model_.skeleton.joints()) parents.push_back(joint.parent);
  std::atomic<size_t> next{0};
  std::mutex error_mutex;
  std::string first_error;
  auto work = [&] {
    InBetweeningController controller(model_, options_);
    std::vector<GlobalPose> steps;  // one request's output, the target's frame last
    std::vector<std::vector<float>> contacts;
    for (size_t i = next++; i < batch.requests.size(); i = next++) {
      const InBetweenRequest& request = batch.requests[i];
      std::string error;
      MotionSequence context, target;
      const Clip context_clip = make_clip(model_.skeleton, batch.frame_time, request.context);
      const Pose target_frames[2] = {*request.target, *request.target};
      const Clip target_clip = make_clip(model_.skeleton, batch.frame_time, target_frames);
      bool ok = build_motion_sequence(context_clip, model_.profile, {}, &context, &error) &&
                build_motion_sequence(target_clip, model_.profile, {}, &target, &error) &&
                controller.start(context, context.num_frames() - 1, &error);
      MotionSequence whole;  // context, truth and target: the true root path
      if (ok && ground_truth_path_) {
        std::vector<Pose> frames(request.context.begin(), request.context.end());
        frames.insert(frames.end(), request.truth.begin(), request.truth.end());
        frames.push_back(*request.target);
        const Clip clip = make_clip(model_.skeleton, batch.frame_time, frames);
        ok = build_motion_sequence(clip, model_.profile, {}, &whole, &error);
        if (ok) {
          // The controller's clock is 0 at the last context frame.
          const double start = (context.num_frames() - 1) * batch.frame_time;
          controller.set_path([&whole, start](double time) {
            PathPoint p;
            const RootTransform root = whole.roots.root_at_time(start + time);
            p.position = root.position;
            p.direction = root.forward();
            p.velocity = whole.roots.velocity_at_time(start + time);
            return p;
          });
        }
      }
      if (ok) {
        KeyPose key = key_pose_at_frame(target, model_.bone_joints, 0);
        std::fill(key.velocities.begin(), key.velocities.end(), Vec3::Zero());
        ok = controller.set_target(key, request.length + 1, {}, &error);
      }
      if (ok) {
        steps.resize(static_cast<size_t>(request.length + 1));
        contacts.resize(steps.size());
      } else {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (first_error.empty()) first_error = error;
        continue;
      }
      for (int f = 0; f <= request.length; ++f) {
        controller.step();
        steps[static_cast<size_t>(f)] = controller.pose();
        const std::span<const float> held = controller.held_contacts();
        contacts[static_cast<size_t>(f)].assign(held.begin(), held.end());
      }
      controller.finish_segment(steps, contacts);
      std::vector<Pose>& poses = (*out)[i].poses;
      poses.reserve(static_cast<size_t>(request.length));
      for (int f = 0; f < request.length; ++f) {
        poses.push_back(controller.clip_pose(steps[static_cast<size_t>(f)]));
      }
      choose_quaternion_signs(parents, request.context.back(), poses, *request.target);
      (*out)[i].arrival = controller.clip_pose(controller.arrival_pose());
      frames_stepped_ += request.length + 1;
      diverged_frames_ += controller.diverged_frames();
      controller.set_path({});  // it refers to this request's `whole`
    }
  };
  std::vector<std::thread> pool;
  const int n = std::min<int>(threads_, static_cast<int>(batch.requests.size()));
  for (int t = 1; t < n; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (!first_error.empty()) throw Error(fmt::format("model {}: {}", name_, first_error));
}

}  // namespace mib::eval
