// `mib generate`: in-between keyframes with a trained model and write the motion as BVH (and GLB).
//
//   mib generate --model M --from A.bvh:120 --to B.bvh:300 --frames 60 -o out.bvh
//   mib generate --model M --keys keys.json -o out.bvh [--glb out.glb] [--html out.html]
//
// The output uses the model's skeleton and the clips' length unit, at the model's frame rate:
// `--context` frames of the start clip before the start frame, then the generated frames up to
// and including the last key. docs/keys_format.md describes the keys file.
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "mib/core/clip_ops.h"
#include "mib/core/kinematics.h"
#include "mib/core/motion_sequence.h"
#include "mib/core/rotation.h"
#include "mib/offline/bvh.h"
#include "mib/offline/error.h"
#include "mib/offline/glb.h"
#include "mib/offline/html_player.h"
#include "mib/offline/keys_file.h"
#include "mib/runtime/controller.h"
#include "mib/runtime/model.h"
#include "mib/runtime/root_path.h"
#include "mib/runtime/sequence_generator.h"

namespace mib::cli {
namespace {

struct GenerateOptions {
  std::string model;
  std::string from, to;
  int frames = 0;
  std::string keys;
  std::string output;
  std::string glb;
  std::string html;
  int context = 10;
  bool no_foot_ik = false;
  bool no_bidirectional = false;
  double trajectory_control = -1.0;
  bool quiet = false;
};

// Clips read once, as motion sequences of the model's character.
class ClipCache {
 public:
  explicit ClipCache(const RuntimeModel& model) : model_(model) {}

  struct Entry {
    MotionSequence sequence;
    double file_fps = 30.0;
    int file_frames = 0;
  };

  const Entry& get(const ClipFrameRef& ref, const std::string& what) {
    const std::string key = ref.clip + (ref.mirror ? "#mirror" : "");
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(ref.clip, ec)) {
      throw Error(fmt::format("{}: {}: no such file", what, ref.clip));
    }
    const Clip clip = read_bvh(ref.clip);
    if (const std::string problem = skeleton_mismatch(model_, clip.skeleton); !problem.empty()) {
      throw Error(fmt::format("{}: {}: not the model's skeleton ({})", what, ref.clip, problem));
    }
    Entry entry;
    entry.file_fps = clip.fps();
    entry.file_frames = clip.num_frames();
    MotionSequenceOptions options;
    options.mirrored = ref.mirror;
    std::string error;
    if (!build_motion_sequence(clip, model_.profile, options, &entry.sequence, &error)) {
      throw Error(fmt::format("{}: {}: {}", what, ref.clip, error));
    }
    return cache_.emplace(key, std::move(entry)).first->second;
  }

  // The frame of the sequence (model frame rate) that file frame `ref.frame` becomes.
  int frame_of(const ClipFrameRef& ref, const std::string& what) {
    const Entry& entry = get(ref, what);
    if (ref.frame >= entry.file_frames) {
      throw Error(fmt::format("{}: {}: frame {} is out of range (the clip has frames 0..{})", what,
                              ref.clip, ref.frame, entry.file_frames - 1));
    }
    const int frame =
        static_cast<int>(std::lround(ref.frame * entry.sequence.fps() / entry.file_fps));
    return std::min(frame, entry.sequence.num_frames() - 1);
  }

 private:
  const RuntimeModel& model_;
  std::map<std::string, Entry> cache_;
};

// Moves a key pose so that its root lands on `root` (positions, rotations and velocities turned
// about the vertical).
void re_root(const RootTransform& root, KeyPose* key) {
  const Quat turn = root.rotation * key->root.rotation.conjugate();
  for (size_t j = 0; j < key->pose.positions.size(); ++j) {
    key->pose.positions[j] = turn * (key->pose.positions[j] - key->root.position) + root.position;
    key->pose.rotations[j] = (turn * key->pose.rotations[j]).normalized();
  }
  for (Vec3& v : key->velocities) v = turn * v;
  key->root = root;
}

RootTransform placement_root(const Placement& place, const RootTransform& start) {
  RootTransform root;
  root.position = Vec3(place.x, 0.0, place.z);
  root.rotation = quat_from_yaw(degrees_to_radians(place.facing_deg));
  if (place.relative) {
    root.position = start.point_to_world(root.position);
    root.position.y() = 0.0;
    root.rotation = (start.rotation * root.rotation).normalized();
  }
  return root;
}

// Style weights from names: exact label names, or a suffix that names one label ("happy" for
// "dataset-1_happy"). Weights are normalised to sum 1.
std::vector<float> resolve_style(const RuntimeModel& model,
                                 const std::vector<std::pair<std::string, double>>& named,
                                 const std::string& where) {
  if (named.empty()) return {};
  if (model.style_labels.empty()) {
    throw Error(fmt::format("{}: the model has no style labels (trained without --styles)", where));
  }
  std::vector<float> weights(model.style_labels.size(), 0.0f);
  double total = 0.0;
  for (const auto& [name, weight] : named) {
    int index = -1;
    std::vector<std::string> matches;
    for (size_t s = 0; s < model.style_labels.size(); ++s) {
      const std::string& label = model.style_labels[s];
      if (label == name) {
        index = static_cast<int>(s);
        matches = {label};
        break;
      }
      if (label.size() > name.size() + 1 &&
          label.compare(label.size() - name.size(), name.size(), name) == 0 &&
          label[label.size() - name.size() - 1] == '_') {
        matches.push_back(label);
        index = static_cast<int>(s);
      }
    }
    if (matches.size() != 1) {
      std::string list;
      for (const std::string& l : (matches.empty() ? model.style_labels : matches)) {
        list += (list.empty() ? "" : ", ") + l;
      }
      throw Error(fmt::format("{}: {} style \"{}\" (the model's styles{}: {})", where,
                              matches.empty() ? "unknown" : "ambiguous", name,
                              matches.empty() ? "" : " it matches", list));
    }
    weights[static_cast<size_t>(index)] += static_cast<float>(weight);
    total += weight;
  }
  if (!(total > 0.0)) throw Error(fmt::format("{}: style weights sum to 0", where));
  for (float& w : weights) w = static_cast<float>(w / total);
  return weights;
}

// --html: the output as a player page, in metres. `context_poses` are local poses of `metres`;
// `key_frames` count from the page's first frame.
void write_generate_html(const GenerateOptions& o, const Skeleton& metres,
                         const std::vector<Pose>& context_poses, const GeneratedSequence& generated,
                         const std::vector<int>& key_frames, const std::vector<std::string>& labels,
                         double fps) {
  HtmlAnimation animation;
  animation.title = std::filesystem::path(o.output).filename().string() + " (mib generate)";
  animation.skeleton = metres;
  animation.fps = fps;
  for (const Pose& pose : context_poses) {
    animation.frames.push_back(forward_kinematics(metres, pose));
  }
  animation.frames.insert(animation.frames.end(), generated.frames.begin(), generated.frames.end());
  animation.key_frames = key_frames;
  animation.key_labels = labels;
  animation.context_frames = static_cast<int>(context_poses.size());
  write_html_player(animation, o.html);
}

void run_generate(const GenerateOptions& o) {
  const bool simple = !o.from.empty() || !o.to.empty();
  if (simple == !o.keys.empty()) {
    throw Error("give either --from, --to and --frames, or --keys");
  }
  if (simple && (o.from.empty() || o.to.empty() || o.frames < 1)) {
    throw Error("--from and --to need --frames N (N >= 1: the frames from the start to the key)");
  }
  if (o.context < 0) throw Error("--context must be >= 0");
  const std::string out_ext = std::filesystem::path(o.output).extension().string();
  if (out_ext != ".bvh") throw Error(fmt::format("{}: the output must be a .bvh file", o.output));
  if (!o.html.empty() && std::filesystem::path(o.html).extension() != ".html") {
    throw Error(fmt::format("{}: --html must name a .html file", o.html));
  }

  RuntimeModel model;
  std::string error;
  if (!read_model(o.model, &model, &error)) throw Error(error);
  const double fps = model.profile.frame_rate;

  KeysFile plan;
  if (simple) {
    plan.start = parse_clip_frame(o.from, "--from");
    KeySpec key;
    key.pose = parse_clip_frame(o.to, "--to");
    key.time_s = o.frames / fps;
    plan.keys.push_back(key);
  } else {
    plan = read_keys_file(o.keys);
  }
  const std::string source = simple ? std::string("--from") : o.keys + ": start";

  ClipCache clips(model);
  const int start_frame = clips.frame_of(plan.start, source);
  const MotionSequence& context = clips.get(plan.start, source).sequence;
  const RootTransform start_root = context.roots.roots[static_cast<size_t>(start_frame)];

  std::vector<SequenceKey> keys;
  for (size_t k = 0; k < plan.keys.size(); ++k) {
    const KeySpec& spec = plan.keys[k];
    const std::string where = simple ? std::string("--to") : fmt::format("{}: keys[{}]", o.keys, k);
    const int frame = clips.frame_of(spec.pose, where);
    SequenceKey key;
    key.pose = key_pose_at_frame(clips.get(spec.pose, where).sequence, model.bone_joints, frame);
    if (spec.place) re_root(placement_root(*spec.place, start_root), &key.pose);
    key.frame = static_cast<int>(std::lround(spec.time_s * fps));
    const int previous = keys.empty() ? 0 : keys.back().frame;
    if (key.frame <= previous) {
      throw Error(fmt::format("{}: time {} s is less than one frame after the previous key", where,
                              spec.time_s));
    }
    key.style = resolve_style(model, spec.style, where);
    keys.push_back(std::move(key));
  }

  ControllerOptions options;
  options.foot_ik = !o.no_foot_ik;
  options.bidirectional = !o.no_bidirectional;
  if (plan.trajectory_control) options.trajectory_control = *plan.trajectory_control;
  if (o.trajectory_control >= 0.0) options.trajectory_control = o.trajectory_control;
  InBetweeningController controller(model, options);
  if (!plan.path_points.empty()) {
    std::vector<RootPathPoint> points;
    for (const PathPointSpec& p : plan.path_points) {
      RootPathPoint point;
      point.time = p.time_s;
      point.position = Vec3(p.x, 0.0, p.z);
      if (p.facing_deg) point.facing = degrees_to_radians(*p.facing_deg);
      if (plan.path_relative) {
        point.position = start_root.point_to_world(point.position);
        point.position.y() = 0.0;
        const Vec3 forward = start_root.forward();
        if (point.facing) *point.facing += std::atan2(forward.x(), forward.z());
      }
      points.push_back(point);
    }
    auto path = std::make_shared<CatmullRomPath>(std::move(points));
    controller.set_path([path](double t) { return path->at(t); });
  }

  const auto begin = std::chrono::steady_clock::now();
  GeneratedSequence generated;
  if (!generate_sequence(&controller, context, start_frame, keys, &generated, &error)) {
    throw Error(fmt::format("{}: {}", simple ? "generate" : o.keys, error));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();

  Clip out;
  out.skeleton = model.skeleton;
  out.frame_time = 1.0 / fps;
  const double unit = model.profile.unit_scale;
  const int first_context = std::max(0, start_frame - o.context);
  for (int f = first_context; f < start_frame; ++f) {
    Pose pose = context.clip.frames[static_cast<size_t>(f)];
    for (Vec3& t : pose.translations) t /= unit;
    out.frames.push_back(std::move(pose));
  }
  for (const GlobalPose& g : generated.frames) {
    out.frames.push_back(controller.clip_pose(g));
  }
  write_bvh(out, o.output);
  if (!o.glb.empty()) {
    GlbWriteOptions glb_options;
    glb_options.unit_scale = unit;
    write_glb(out, o.glb, glb_options);
  }
  const int steps = static_cast<int>(generated.frames.size()) - 1;
  std::printf("wrote %s: %d frames at %g fps (%d context, %d generated), %zu keys, %.2f ms/frame\n",
              o.output.c_str(), out.num_frames(), fps, start_frame - first_context, steps,
              keys.size(), steps > 0 ? 1000.0 * seconds / steps : 0.0);
  if (!o.quiet) {
    for (size_t k = 0; k < generated.reach.size(); ++k) {
      std::printf("  key %zu at frame %d: reach error before correction %.1f cm, %.1f deg\n", k + 1,
                  keys[k].frame + (start_frame - first_context),
                  100.0 * generated.reach[k].position_m,
                  radians_to_degrees(generated.reach[k].rotation_rad));
    }
  }
  if (!o.glb.empty()) std::printf("wrote %s\n", o.glb.c_str());

  if (!o.html.empty()) {
    std::vector<int> key_frames;
    std::vector<std::string> labels;
    for (size_t k = 0; k < keys.size(); ++k) {
      const ClipFrameRef& ref = plan.keys[k].pose;
      key_frames.push_back(keys[k].frame + (start_frame - first_context));
      labels.push_back(fmt::format("key {}: {}:{}{}", k + 1,
                                   std::filesystem::path(ref.clip).filename().string(), ref.frame,
                                   ref.mirror ? ":mirror" : ""));
    }
    const std::vector<Pose> context_poses(context.clip.frames.begin() + first_context,
                                          context.clip.frames.begin() + start_frame);
    write_generate_html(o, controller.skeleton(), context_poses, generated, key_frames, labels,
                        fps);
    std::printf("wrote %s\n", o.html.c_str());
  }
}

}  // namespace

void register_generate_command(CLI::App& app) {
  auto options = std::make_shared<GenerateOptions>();
  CLI::App* command = app.add_subcommand(
      "generate", "In-between keyframes with a trained model; write the motion as BVH (and GLB)");
  command->add_option("--model", options->model, "Model file (.mib) from mib train")->required();
  command->add_option("--from", options->from,
                      "Start: FILE.bvh:FRAME[:mirror] (the frames before it are the context)");
  command->add_option("--to", options->to, "Keyframe to reach: FILE.bvh:FRAME[:mirror]");
  command->add_option("--frames", options->frames, "Frames from the start to the keyframe");
  command->add_option("--keys", options->keys,
                      "Keys file (JSON: start, keys with times and styles, path); see "
                      "docs/keys_format.md");
  command->add_option("-o,--output", options->output, "Output BVH file")->required();
  command->add_option("--glb", options->glb, "Also write a GLB file (skeleton + animation)");
  command->add_option("--html", options->html,
                      "Also write an HTML page that plays the motion (opens offline in a browser)");
  command
      ->add_option("--context", options->context,
                   "Frames of the start clip to put before the start frame")
      ->capture_default_str();
  command->add_flag("--no-foot-ik", options->no_foot_ik, "Do not lock the feet");
  command->add_flag("--no-bidirectional", options->no_bidirectional,
                    "Ego-centric predictions only (the paper's ablation)");
  command->add_option("--trajectory-control", options->trajectory_control,
                      "How strongly a path replaces the predicted trajectory, 0..1");
  command->add_flag("-q,--quiet", options->quiet, "Print only the summary line");
  command->footer(
      "Examples:\n"
      "  mib generate --model models/bandai-namco.mib --from examples/walk_normal.bvh:40 \\\n"
      "      --to examples/run_normal.bvh:20 --frames 45 -o out.bvh\n"
      "  mib generate --model models/bandai-namco.mib --keys examples/keys.json -o out.bvh "
      "--glb out.glb");
  command->callback([options] { run_generate(*options); });
}

}  // namespace mib::cli
