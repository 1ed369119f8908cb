// `mib inspect FILE... [--json] [--profile P.json]`: what mib sees in motion files.
//
// Per file: the joint tree, frame count, frame rate, duration, a guess of the length unit, and the
// skeleton profile mib would use (derived from names and topology, or a --profile file applied over
// the derived one). A file that cannot be read is reported and the others are still inspected, so
// one bad file in a dataset does not hide the rest; the exit status is then 1.
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "mib/core/clip.h"
#include "mib/core/clip_ops.h"
#include "mib/core/mirror.h"
#include "mib/offline/bvh.h"
#include "mib/offline/error.h"
#include "mib/offline/file_util.h"
#include "mib/offline/profile_io.h"
#include "mib/offline/scene_import.h"

namespace mib::cli {
namespace {

using nlohmann::ordered_json;

struct InspectOptions {
  std::vector<std::string> files;
  bool json = false;
  std::string profile_path;
};

// The profile shown for a file, or why there is none.
struct ProfileReport {
  std::optional<SkeletonProfile> profile;
  std::string source;  // "derived", "P.json" or "derived + P.json"
  std::string note;    // why derivation failed, when it did
};

Clip read_clip(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".fbx" || ext == ".glb" || ext == ".gltf" || ext == ".dae") return import_scene(path);
  return read_bvh(path);
}

// Derivation failing is a finding about the skeleton, not an error of `inspect`; an override file
// that does not fit the skeleton is an error, since the user asked for that file to be used.
ProfileReport resolve_profile(const Clip& clip, const std::string& file,
                              const std::optional<std::string>& override_text,
                              const std::string& override_path) {
  ProfileReport report;
  SkeletonProfile base;
  bool derived = false;
  try {
    base = derive_profile(clip);
    derived = true;
  } catch (const Error& e) {
    report.note = e.what();
  }
  if (!override_text) {
    if (derived) {
      report.profile = base;
      report.source = "derived";
    }
    return report;
  }
  SkeletonProfile profile = parse_profile(*override_text, override_path, base);
  const std::string problem = validate_profile(profile, clip.skeleton);
  if (!problem.empty()) {
    throw Error(file + ": profile " + override_path + " does not fit this skeleton: " + problem +
                (derived ? "" : " (" + report.note + ")"));
  }
  report.profile = std::move(profile);
  report.source = derived ? "derived + " + override_path : override_path;
  return report;
}

const char* facing_method_name(FacingMethod method) {
  return method == FacingMethod::kNeckHips ? "neck_hips" : "hips_and_shoulders";
}

// Rounds to `decimals` places; dividing by a power of ten keeps 30.0003 -> 30 exact.
double rounded(double x, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::round(x * scale) / scale;
}

// Depth-first joint order with depths, iteratively (a rig can be a few thousand joints deep).
std::vector<std::pair<int, int>> joint_tree(const Skeleton& skeleton) {
  std::vector<std::vector<int>> children(skeleton.num_joints());
  for (int j = 1; j < skeleton.num_joints(); ++j) children[skeleton.joint(j).parent].push_back(j);
  std::vector<std::pair<int, int>> order;
  std::vector<std::pair<int, int>> stack = {{0, 0}};
  while (!stack.empty()) {
    const auto [joint, depth] = stack.back();
    stack.pop_back();
    order.emplace_back(joint, depth);
    for (auto it = children[joint].rbegin(); it != children[joint].rend(); ++it) {
      stack.emplace_back(*it, depth + 1);
    }
  }
  return order;
}

std::vector<std::pair<std::string, std::string>> shown_mirror_pairs(const Clip& clip,
                                                                    const ProfileReport& report) {
  if (report.profile) return report.profile->mirror_pairs;
  return mirror_pairs(clip.skeleton, mirror_map_from_names(clip.skeleton));
}

void print_text(const std::string& file, const Clip& clip, const ProfileReport& report) {
  const Skeleton& skeleton = clip.skeleton;
  fmt::print("{}\n", file);
  fmt::print("  joints: {}   frames: {}   fps: {:g}   duration: {:.3f} s   units: {}\n",
             skeleton.num_joints(), clip.num_frames(), rounded(clip.fps(), 3), clip.duration_s(),
             guess_length_unit(clip));
  fmt::print("  hierarchy:\n");
  for (const auto& [joint, depth] : joint_tree(skeleton)) {
    fmt::print("    {:{}}{}{}\n", "", 2 * depth, skeleton.joint(joint).name,
               skeleton.joint(joint).end_site ? "  (end site)" : "");
  }
  std::string pairs;
  for (const auto& [left, right] : shown_mirror_pairs(clip, report)) {
    pairs += (pairs.empty() ? "" : ", ") + left + "/" + right;
  }
  if (!report.profile) {
    fmt::print("  mirror pairs: {}\n", pairs.empty() ? "(none)" : pairs);
    fmt::print("  profile: not derived: {}\n", report.note);
    return;
  }
  const SkeletonProfile& p = *report.profile;
  fmt::print("  profile ({}):\n", report.source);
  fmt::print("    root bone: {}\n", p.root_bone);
  if (p.facing == FacingMethod::kNeckHips) {
    fmt::print("    facing: neck_hips ({} - {})\n", p.neck, p.root_bone);
  } else {
    fmt::print("    facing: hips_and_shoulders ({}/{}, {}/{})\n", p.left_hip, p.right_hip,
               p.left_shoulder, p.right_shoulder);
  }
  // One threshold pair for all contacts is the usual case; list them per contact otherwise.
  const bool uniform = std::all_of(p.contacts.begin(), p.contacts.end(), [&](const ContactBone& c) {
    return c.height_threshold == p.contacts.front().height_threshold &&
           c.velocity_threshold == p.contacts.front().velocity_threshold;
  });
  std::string contacts;
  for (const ContactBone& c : p.contacts) {
    contacts += (contacts.empty() ? "" : ", ") + c.bone + (c.end_site ? " (end site)" : "");
    if (!uniform) {
      contacts += fmt::format(" [{:g} m, {:g} m/s]", c.height_threshold, c.velocity_threshold);
    }
  }
  if (uniform && !p.contacts.empty()) {
    contacts +=
        fmt::format("   [height <= {:g} m, speed <= {:g} m/s]", p.contacts.front().height_threshold,
                    p.contacts.front().velocity_threshold);
  }
  fmt::print("    contacts: {}\n", contacts.empty() ? "(none)" : contacts);
  fmt::print("    mirror pairs: {}\n", pairs.empty() ? "(none)" : pairs);
  fmt::print("    unit scale: {:g}   frame rate: {:g}\n", p.unit_scale, p.frame_rate);
}

ordered_json json_report(const std::string& file, const Clip& clip, const ProfileReport& report) {
  const Skeleton& skeleton = clip.skeleton;
  ordered_json out;
  out["file"] = file;
  out["joints"] = skeleton.num_joints();
  ordered_json names = ordered_json::array();
  ordered_json parents = ordered_json::array();
  ordered_json end_sites = ordered_json::array();
  for (const Joint& joint : skeleton.joints()) {
    names.push_back(joint.name);
    parents.push_back(joint.parent);
    if (joint.end_site) end_sites.push_back(joint.name);
  }
  out["joint_names"] = names;
  out["parents"] = parents;
  out["end_sites"] = end_sites;
  out["frames"] = clip.num_frames();
  // Files store the frame time with about six digits; three decimals of fps is what they carry.
  out["fps"] = rounded(clip.fps(), 3);
  out["frame_time"] = clip.frame_time;
  out["duration_s"] = rounded(clip.duration_s(), 3);
  out["units"] = guess_length_unit(clip);
  ordered_json pairs = ordered_json::array();
  for (const auto& [left, right] : shown_mirror_pairs(clip, report)) {
    pairs.push_back({left, right});
  }
  out["mirror_pairs"] = pairs;
  ordered_json contacts = ordered_json::array();
  if (report.profile) {
    const SkeletonProfile& p = *report.profile;
    for (const ContactBone& c : p.contacts) contacts.push_back(c.bone);
    out["root_bone"] = p.root_bone;
    ordered_json facing;
    facing["method"] = facing_method_name(p.facing);
    if (p.facing == FacingMethod::kNeckHips) {
      facing["neck"] = p.neck;
    } else {
      facing["left_hip"] = p.left_hip;
      facing["right_hip"] = p.right_hip;
      facing["left_shoulder"] = p.left_shoulder;
      facing["right_shoulder"] = p.right_shoulder;
    }
    out["facing"] = facing;
    out["contacts"] = contacts;
    out["profile_source"] = report.source;
    out["profile"] = ordered_json::parse(format_profile(p));
  } else {
    out["root_bone"] = nullptr;
    out["facing"] = nullptr;
    out["contacts"] = contacts;
    out["profile_error"] = report.note;
  }
  return out;
}

std::string dump_line(const ordered_json& value) {
  // Joint names come from files and need not be UTF-8; replace rather than throw.
  return value.dump(-1, ' ', false, ordered_json::error_handler_t::replace);
}

void run_inspect(const InspectOptions& options) {
  std::optional<std::string> override_text;
  if (!options.profile_path.empty()) {
    override_text = read_file(options.profile_path);
    // Syntax and type errors are the same for every file: report them once, before any output.
    parse_profile(*override_text, options.profile_path);
  }
  int failed = 0;
  std::string first_error;
  for (const std::string& file : options.files) {
    try {
      const Clip clip = read_clip(file);
      const ProfileReport report = resolve_profile(clip, file, override_text, options.profile_path);
      if (options.json) {
        fmt::print("{}\n", dump_line(json_report(file, clip, report)));
      } else {
        print_text(file, clip, report);
      }
    } catch (const Error& e) {
      ++failed;
      if (first_error.empty()) first_error = e.what();
      if (options.json) {
        fmt::print("{}\n", dump_line(ordered_json{{"file", file}, {"error", e.what()}}));
      }
      // A single file's error is printed once, by main; with several, each is printed as it
      // happens and a summary ends the run.
      if (options.files.size() > 1) {
        std::fflush(stdout);
        std::fprintf(stderr, "mib: error: %s\n", e.what());
      }
    }
    std::fflush(stdout);
  }
  if (failed == 0) return;
  if (options.files.size() == 1) throw Error(first_error);
  throw Error(fmt::format("{} of {} files could not be inspected", failed, options.files.size()));
}

}  // namespace

void register_inspect_command(CLI::App& app) {
  auto options = std::make_shared<InspectOptions>();
  CLI::App* command = app.add_subcommand(
      "inspect", "Show a motion file's skeleton, frames, units and derived skeleton profile");
  command
      ->add_option("files", options->files,
                   "Motion files: BVH, or FBX, GLB, glTF and COLLADA through assimp")
      ->required()
      ->type_name("FILE");
  command->add_flag("--json", options->json, "Print one JSON object per file, one per line");
  command
      ->add_option("--profile", options->profile_path,
                   "Profile JSON applied over the derived profile (absent keys keep the "
                   "derived values)")
      ->type_name("P.json");
  command->footer(
      "Examples:\n"
      "  mib inspect walk.bvh                     joint tree, frames, units, derived profile\n"
      "  mib inspect --json data/*.bvh            one JSON object per file, one per line\n"
      "  mib inspect walk.bvh --profile rig.json  check an override profile against a clip\n"
      "  mib inspect --json walk.bvh | jq .profile > rig.json\n"
      "                                           start a profile file from the derived one\n"
      "A file that cannot be read is reported and the others are still inspected; the exit\n"
      "status is then 1.");
  command->callback([options] { run_inspect(*options); });
}

}  // namespace mib::cli
