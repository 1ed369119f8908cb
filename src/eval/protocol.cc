#include "mib/eval/protocol.h"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <span>

#include "mib/core/kinematics.h"
#include "mib/eval/global_motion.h"
#include "mib/eval/lafan1_windows.h"
#include "mib/eval/metrics.h"
#include "mib/eval/npss.h"
#include "mib/eval/position_stats.h"
#include "mib/offline/error.h"
#include "mib/offline/profile_io.h"

namespace mib::eval {
namespace {

constexpr double kFloorBinM = 0.005;     // histogram bin for the feet's floor level, metres
constexpr int kFacingSampleStride = 20;  // training frames sampled to find the facing axis

struct Setup {
  Protocol protocol = Protocol::kLafan1;
  const Skeleton* skeleton = nullptr;
  double frame_time = 1.0 / 30.0;
  Canonicalisation canon;
  ScoringKinematics kinematics;
  PositionStats stats;
  const SkeletonProfile* profile = nullptr;
  std::vector<FootPoint> feet;               // long protocol
  std::vector<FootSkateOptions> foot_skate;  // per test clip, with its floor levels
};

// What the ground truth of one window gives every method to be compared with.
struct TruthWindow {
  GlobalMotion transition;  // frames 10..9+n
  Eigen::MatrixXd quaternions;
  GlobalMotion target;     // frame 10+n (long protocol)
  GlobalMotion steps;      // frames 9..9+n (long protocol)
  LengthScores reference;  // the ground truth's own foot skate and joint updates
};

void check_same_skeleton(const EvalClip& reference, const EvalClip& other) {
  const Skeleton& a = reference.clip.skeleton;
  const Skeleton& b = other.clip.skeleton;
  if (a.num_joints() != b.num_joints()) {
    throw Error(
        fmt::format("{}: skeleton has {} joints, {} has {}: all clips of an evaluation "
                    "must share one skeleton",
                    other.path, b.num_joints(), reference.path, a.num_joints()));
  }
  for (int j = 0; j < a.num_joints(); ++j) {
    if (a.joint(j).name != b.joint(j).name || a.joint(j).parent != b.joint(j).parent) {
      throw Error(
          fmt::format("{}: joint {} is '{}', in {} it is '{}': all clips of an "
                      "evaluation must share one skeleton",
                      other.path, j, b.joint(j).name, reference.path, a.joint(j).name));
    }
  }
}

void check_frame_rate(const EvalClip& reference, const EvalClip& other) {
  const double a = reference.clip.frame_time;
  const double b = other.clip.frame_time;
  if (std::abs(a - b) > 1e-4 * a) {
    throw Error(
        fmt::format("{}: {:.3f} fps, but {} has {:.3f} fps; resample first (transition "
                    "lengths are in frames)",
                    other.path, 1.0 / b, reference.path, 1.0 / a));
  }
}

void merge_into(const LengthScores& window, LengthScores* total) {
  total->windows += window.windows;
  for (const auto& [key, accumulator] : window.metrics) total->metrics[key].merge(accumulator);
}

// The height at which each foot of a clip stands on the floor: the median of the fullest 0.5 cm
// bin among the lowest quarter of its heights over the clip. Per clip, because takes differ by
// centimetres (LaFAN1's subject1 stands its toes at 0 cm, subjects 2-4 at about 2 cm); the
// standing level rather than the minimum, so that the 1.5 cm threshold is measured from where the
// foot rests; the lowest quarter only, so that a take spent crawling or lying (whose fullest bin
// is a knee-high foot) still finds the floor.
std::vector<FootPoint> feet_on_floor(const std::vector<FootPoint>& feet, const Clip& clip,
                                     double unit_scale) {
  std::vector<FootPoint> result = feet;
  if (feet.empty() || clip.frames.empty()) return result;
  const double bin = kFloorBinM / unit_scale;
  std::vector<std::vector<double>> heights(feet.size());
  GlobalPose global;
  for (const Pose& pose : clip.frames) {
    forward_kinematics(clip.skeleton, pose, &global);
    for (size_t i = 0; i < feet.size(); ++i) {
      const size_t joint = static_cast<size_t>(feet[i].joint);
      heights[i].push_back(
          (global.rotations[joint] * feet[i].local_offset + global.positions[joint]).y());
    }
  }
  for (size_t i = 0; i < feet.size(); ++i) {
    std::vector<double>& h = heights[i];
    std::sort(h.begin(), h.end());
    const size_t lowest = std::max<size_t>(1, h.size() / 4);
    size_t best_begin = 0;
    size_t best_count = 0;
    for (size_t begin = 0; begin < lowest;) {
      const double edge = std::floor(h[begin] / bin) * bin + bin;
      size_t end = begin;
      while (end < lowest && h[end] < edge) ++end;
      if (end - begin > best_count) {
        best_count = end - begin;
        best_begin = begin;
      }
      begin = end;
    }
    result[i].ground_height = h[best_begin + best_count / 2];
  }
  return result;
}

// Long-protocol measures of a motion: foot skate and joint updates over the steps from the last
// context frame through the transition (`poses` and `motion`: frames 9..9+n). The ground truth's
// are the reference each method is shown beside.
void score_motion(const Setup& setup, int clip_index, std::span<const Pose> poses,
                  const GlobalMotion& motion, bool truth, LengthScores* scores) {
  const std::string suffix = truth ? "_ground_truth" : "";
  if (!setup.feet.empty()) {
    accumulate_foot_skate(motion, setup.foot_skate[static_cast<size_t>(clip_index)],
                          &scores->metrics["foot_skate" + suffix]);
    accumulate_foot_penetration(motion, setup.foot_skate[static_cast<size_t>(clip_index)],
                                &scores->metrics["foot_penetration" + suffix]);
  }
  accumulate_joint_updates(poses, setup.frame_time, &scores->metrics["joint_updates" + suffix]);
}

TruthWindow make_truth(const Setup& setup, const MotionWindow& window, int n) {
  TruthWindow truth;
  const std::span<const Pose> frames(window.frames);
  const size_t count = static_cast<size_t>(n);
  global_motion(setup.kinematics, frames.subspan(kContextFrames, count), &truth.transition);
  truth.quaternions = flattened_quaternions(truth.transition);
  if (setup.protocol == Protocol::kLong) {
    global_motion(setup.kinematics, frames.subspan(kContextFrames + count, 1), &truth.target);
    const std::span<const Pose> steps = frames.subspan(kContextFrames - 1, count + 1);
    global_motion(setup.kinematics, steps, &truth.steps);
    score_motion(setup, window.clip_index, steps, truth.steps, true, &truth.reference);
  }
  return truth;
}

// Scratch motions of score_window, kept between calls to reuse their memory.
struct ScoringBuffers {
  GlobalMotion transition, steps, arrival;
};

LengthScores score_window(const Setup& setup, const MotionWindow& window, const TruthWindow& truth,
                          const InBetweenAnswer& answer, ScoringBuffers* buffers) {
  LengthScores scores;
  scores.windows = 1;
  global_motion(setup.kinematics, answer.poses, &buffers->transition);
  accumulate_l2q(truth.transition, buffers->transition, &scores.metrics["l2q"]);
  accumulate_l2p(truth.transition, buffers->transition, setup.stats, &scores.metrics["l2p"]);
  accumulate_npss(truth.quaternions, flattened_quaternions(buffers->transition),
                  &scores.metrics["npss"]);
  if (setup.protocol == Protocol::kLong) {
    std::vector<Pose> steps;
    steps.reserve(answer.poses.size() + 1);
    steps.push_back(window.frames[kContextFrames - 1]);
    steps.insert(steps.end(), answer.poses.begin(), answer.poses.end());
    global_motion(setup.kinematics, steps, &buffers->steps);
    score_motion(setup, window.clip_index, steps, buffers->steps, false, &scores);
    // Target reach: where the method arrived on the keyframe's frame, before any correction.
    global_motion(setup.kinematics, std::span<const Pose>(&answer.arrival, 1), &buffers->arrival);
    accumulate_target_reach(buffers->arrival, 0, truth.target, 0, setup.profile->unit_scale,
                            &scores.metrics["reach_cm"], &scores.metrics["reach_deg"]);
    for (const auto& [key, accumulator] : truth.reference.metrics)
      scores.metrics[key] = accumulator;
  }
  return scores;
}

void check_pose(const InBetweener& method, const Pose& pose, int joints) {
  if (pose.num_joints() != joints || static_cast<int>(pose.translations.size()) != joints) {
    throw Error(fmt::format("method {} returned a pose of {} joints for a skeleton of {}",
                            method.name(), pose.num_joints(), joints));
  }
}

void check_answers(const InBetweener& method, const InBetweenBatch& batch,
                   const std::vector<InBetweenAnswer>& answers, int joints) {
  if (answers.size() != batch.requests.size()) {
    throw Error(fmt::format("method {} answered {} of {} requests", method.name(), answers.size(),
                            batch.requests.size()));
  }
  for (size_t i = 0; i < answers.size(); ++i) {
    if (static_cast<int>(answers[i].poses.size()) != batch.requests[i].length) {
      throw Error(fmt::format("method {} returned {} poses for a transition of {} frames",
                              method.name(), answers[i].poses.size(), batch.requests[i].length));
    }
    for (const Pose& pose : answers[i].poses) check_pose(method, pose, joints);
    check_pose(method, answers[i].arrival, joints);
  }
}

}  // namespace

Protocol parse_protocol(const std::string& name) {
  if (name == "lafan1") return Protocol::kLafan1;
  if (name == "long") return Protocol::kLong;
  throw Error("unknown protocol '" + name + "' (expected lafan1 or long)");
}

std::string protocol_name(Protocol protocol) {
  return protocol == Protocol::kLafan1 ? "lafan1" : "long";
}

std::vector<int> default_lengths(Protocol protocol) {
  if (protocol == Protocol::kLafan1) return {5, 15, 30, 45};
  return {30, 45, 60, 75, 90, 105, 120};
}

namespace {

std::vector<int> checked_lengths(const EvalOptions& options) {
  std::vector<int> lengths =
      options.lengths.empty() ? default_lengths(options.protocol) : options.lengths;
  for (const int n : lengths) {
    if (n < 1) throw Error(fmt::format("transition length {} must be at least 1 frame", n));
    if (options.protocol == Protocol::kLafan1 &&
        kContextFrames + n + 1 > kLafan1TestWindows.length) {
      throw Error(
          fmt::format("transition length {} does not fit the lafan1 protocol's 65-frame "
                      "windows (at most {}); use --protocol long",
                      n, kLafan1TestWindows.length - kContextFrames - 1));
    }
  }
  return lengths;
}

// The long protocol's profile-given conventions: root bone, facing axis, feet and their floors.
void configure_long(const EvalOptions& options, const std::vector<EvalClip>& train,
                    const std::vector<EvalClip>& test, SkeletonProfile* profile, Setup* setup,
                    EvalResults* results) {
  const EvalClip& reference = test.front();
  const Skeleton& skeleton = *setup->skeleton;
  if (options.profile) {
    *profile = *options.profile;
    results->notes.push_back("profile: " + profile->name);
  } else {
    *profile = derive_profile(reference.clip);
    results->notes.push_back("profile: derived from " + reference.path);
  }
  const std::string problem = validate_profile(*profile, skeleton);
  if (!problem.empty()) throw Error("profile does not fit the skeleton: " + problem);
  setup->profile = profile;
  setup->canon.root_joint = skeleton.find(profile->root_bone);
  std::vector<const Pose*> samples;
  for (const EvalClip& clip : train) {
    for (int f = 0; f < clip.clip.num_frames(); f += kFacingSampleStride) {
      samples.push_back(&clip.clip.frames[static_cast<size_t>(f)]);
    }
  }
  setup->canon.facing_axis = derive_facing_axis(skeleton, *profile, samples);
  setup->feet = foot_points(*profile, skeleton);
  for (const EvalClip& clip : test) {
    FootSkateOptions foot_skate;
    foot_skate.feet = feet_on_floor(setup->feet, clip.clip, profile->unit_scale);
    foot_skate.unit_scale = profile->unit_scale;
    foot_skate.frame_time = setup->frame_time;
    setup->foot_skate.push_back(std::move(foot_skate));
  }

  const Vec3& axis = setup->canon.facing_axis;
  results->notes.push_back(
      fmt::format("canonicalisation: centre and face on {}, facing axis ({:g}, {:g}, {:g}) in "
                  "its frame",
                  profile->root_bone, axis.x(), axis.y(), axis.z()));
  std::string feet;
  for (const FootPoint& foot : setup->feet) {
    feet += fmt::format("{}{}{}", feet.empty() ? "" : ", ", skeleton.joint(foot.joint).name,
                        foot.local_offset.isZero() ? "" : " end site");
  }
  results->notes.push_back(
      setup->feet.empty()
          ? std::string("foot skate: the profile names no foot contacts; not measured")
          : "foot skate: " + feet +
                "; floor = per test clip, each foot's most frequent height among its lowest "
                "quarter; "
                "events = "
                "frame pairs with height < 1.5 cm above it and |vertical speed| < 1 m/s, in cm "
                "per frame at the clips' frame rate");
  results->notes.push_back(
      fmt::format("units: {:g} m per file unit (profile unit_scale)", profile->unit_scale));
}

// Training statistics (and, for lafan1, the fixed scoring offsets) from windows 50/20.
void compute_statistics(const std::vector<EvalClip>& train, const EvalOptions& options,
                        const EvalProgress& progress, Setup* setup, EvalResults* results) {
  PositionStatsAccumulator accumulator(setup->skeleton->num_joints());
  GlobalMotion motion;
  for (size_t c = 0; c < train.size(); ++c) {
    const Clip& clip = train[c].clip;
    const std::vector<MotionWindow> windows =
        cut_windows(clip, static_cast<int>(c), kLafan1TrainWindows, setup->canon);
    if (options.protocol == Protocol::kLafan1 && !setup->kinematics.fixed_offsets &&
        !windows.empty()) {
      setup->kinematics.fixed_offsets = windows.front().frames.front().translations;
    }
    for (const MotionWindow& window : windows) {
      global_motion(setup->kinematics, window.frames, &motion);
      accumulator.add(motion);
    }
    results->train.files += 1;
    results->train.frames += clip.num_frames();
    results->train.windows += static_cast<long long>(windows.size());
    if (progress) {
      progress("statistics", static_cast<long long>(c + 1), static_cast<long long>(train.size()));
    }
  }
  if (results->train.windows == 0) {
    throw Error(
        fmt::format("the training files give no {0}-frame windows (each needs more than "
                    "{0} frames)",
                    kLafan1TrainWindows.length));
  }
  setup->stats = accumulator.finish(options.sample_std);
  results->notes.push_back(fmt::format(
      "L2P statistics: {} training windows of {} frames every {}, {} standard deviation",
      results->train.windows, kLafan1TrainWindows.length, kLafan1TrainWindows.offset,
      options.sample_std ? "sample (N - 1)" : "population (N)"));
}

WindowScheme test_scheme(Protocol protocol, int n) {
  return protocol == Protocol::kLafan1 ? kLafan1TestWindows
                                       : WindowScheme{kContextFrames + n + 10, 40};
}

// Runs every method on one batch of windows of transition length n and adds the scores.
class BatchScorer {
 public:
  BatchScorer(const Setup& setup, const std::vector<EvalClip>& test,
              const std::vector<InBetweener*>& methods, EvalResults* results)
      : setup_(setup), test_(test), methods_(methods), results_(results) {}

  // Returns how many (window, method) pairs were scored.
  long long score(const std::vector<MotionWindow>& windows, int n,
                  const std::function<void(const std::string&)>& after_method) {
    truths_.clear();
    for (const MotionWindow& window : windows) truths_.push_back(make_truth(setup_, window, n));
    InBetweenBatch batch;
    batch.skeleton = setup_.skeleton;
    batch.profile = setup_.profile;
    batch.frame_time = setup_.frame_time;
    for (const MotionWindow& window : windows) {
      const std::span<const Pose> frames(window.frames);
      batch.requests.push_back(InBetweenRequest{
          frames.first(kContextFrames), &window.frames[static_cast<size_t>(kContextFrames + n)], n,
          frames.subspan(kContextFrames, static_cast<size_t>(n))});
    }
    for (size_t m = 0; m < methods_.size(); ++m) {
      methods_[m]->in_between(batch, &answers_);
      check_answers(*methods_[m], batch, answers_, setup_.skeleton->num_joints());
      MethodResults& method = results_->methods[m];
      for (size_t w = 0; w < windows.size(); ++w) {
        const LengthScores scores =
            score_window(setup_, windows[w], truths_[w], answers_[w], &buffers_);
        merge_into(scores, &method.overall[n]);
        const std::string& label = test_[static_cast<size_t>(windows[w].clip_index)].label;
        if (!label.empty()) merge_into(scores, &method.by_class[label][n]);
      }
      if (after_method) after_method(method.name);
    }
    return static_cast<long long>(windows.size() * methods_.size());
  }

 private:
  const Setup& setup_;
  const std::vector<EvalClip>& test_;
  const std::vector<InBetweener*>& methods_;
  EvalResults* results_;
  std::vector<TruthWindow> truths_;
  std::vector<InBetweenAnswer> answers_;
  ScoringBuffers buffers_;
};

}  // namespace

EvalResults evaluate(const std::vector<EvalClip>& train, const std::vector<EvalClip>& test,
                     const std::vector<InBetweener*>& methods, const EvalOptions& options,
                     const EvalProgress& progress) {
  const auto started = std::chrono::steady_clock::now();
  if (train.empty()) throw Error("no training files (--train): L2P needs their statistics");
  if (test.empty()) throw Error("no test files (--test)");
  if (methods.empty()) throw Error("no method to evaluate");
  const EvalClip& reference = test.front();
  for (const EvalClip& clip : train) check_same_skeleton(reference, clip);
  for (const EvalClip& clip : test) {
    check_same_skeleton(reference, clip);
    check_frame_rate(reference, clip);
  }

  EvalResults results;
  results.protocol = protocol_name(options.protocol);
  results.lengths = checked_lengths(options);
  Setup setup;
  setup.protocol = options.protocol;
  setup.skeleton = &reference.clip.skeleton;
  setup.frame_time = reference.clip.frame_time;
  setup.kinematics.skeleton = setup.skeleton;
  results.frame_rate = 1.0 / setup.frame_time;
  SkeletonProfile profile;  // outlives `setup`, which points at it
  if (options.protocol == Protocol::kLong) {
    configure_long(options, train, test, &profile, &setup, &results);
  } else {
    results.notes.push_back("canonicalisation: centre and face on joint 0 (" +
                            setup.skeleton->joint(0).name +
                            "), facing axis (0, 1, 0); forward kinematics with the first "
                            "training window's offsets");
  }
  results.skeleton = fmt::format("{} joints, root {}", setup.skeleton->num_joints(),
                                 setup.skeleton->joint(setup.canon.root_joint).name);
  compute_statistics(train, options, progress, &setup, &results);

  long long total = 0;
  for (const int n : results.lengths) {
    for (const EvalClip& clip : test) {
      total += static_cast<long long>(
          window_starts(clip.clip.num_frames(), test_scheme(options.protocol, n)).size());
    }
  }
  total *= static_cast<long long>(methods.size());
  if (total == 0) throw Error("the test files give no windows (each needs more frames)");
  for (const EvalClip& clip : test) {
    results.test.files += 1;
    results.test.frames += clip.clip.num_frames();
  }
  results.methods.resize(methods.size());
  for (size_t m = 0; m < methods.size(); ++m) {
    results.methods[m].name = methods[m]->name();
    results.methods[m].display_name = methods[m]->display_name();
  }

  // Test windows, length by length, clip by clip, in batches: only one batch is in memory.
  BatchScorer scorer(setup, test, methods, &results);
  const size_t batch_size = static_cast<size_t>(std::max(1, options.batch_size));
  long long done = 0;
  for (const int n : results.lengths) {
    const int keep = options.protocol == Protocol::kLafan1 ? kContextFrames + n + 1 : 0;
    std::vector<MotionWindow> pending;
    auto flush = [&] {
      if (pending.empty()) return;
      const long long per_method = static_cast<long long>(pending.size());
      scorer.score(pending, n, [&](const std::string& method) {
        done += per_method;
        if (progress) progress(fmt::format("n={} {}", n, method), done, total);
      });
      pending.clear();
    };
    for (size_t c = 0; c < test.size(); ++c) {
      std::vector<MotionWindow> windows = cut_windows(
          test[c].clip, static_cast<int>(c), test_scheme(options.protocol, n), setup.canon, keep);
      results.test.windows += static_cast<long long>(windows.size());
      for (MotionWindow& window : windows) {
        pending.push_back(std::move(window));
        if (pending.size() >= batch_size) flush();
      }
    }
    flush();
  }

  results.metrics = {"l2q", "l2p", "npss"};
  if (options.protocol == Protocol::kLong) {
    if (!setup.feet.empty()) {
      results.metrics.insert(results.metrics.end(), {"foot_skate", "foot_penetration"});
    }
    results.metrics.insert(results.metrics.end(), {"joint_updates", "reach_cm", "reach_deg"});
  }
  results.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return results;
}

}  // namespace mib::eval
