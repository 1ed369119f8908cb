// `mib convert`: BVH, FBX, glTF or GLB in; BVH, GLB or an HTML player page out; optionally
// resampled, rescaled and mirrored on the way.
//
// Order of operations: read (scene files are sampled directly at --fps, BVH files are resampled
// after reading), then --scale, then --mirror, then write.
//
// Units. BVH output is written in the clip's own units (after --scale). GLB output is always in
// metres: its unit scale (file units -> metres) is the profile's unit_scale, or else the one
// guess_length_unit reads off the input's body height, taken before --scale. --scale is treated as
// a change of units, not of size: a clip scaled by S is in units 1/S times as large, so the GLB
// unit scale becomes unit_scale / S and the GLB comes out the same size in metres with or without
// --scale (only BVH output shows the difference). To fix a wrong unit guess for GLB output, give a
// profile whose unit_scale is right. HTML output (a page that plays the clip) is in metres the same
// way. Scene files keep their own units (glTF metres, FBX usually centimetres), so converting
// GLB -> BVH gives a BVH in metres unless --scale says otherwise.
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "commands.h"
#include "mib/core/clip.h"
#include "mib/core/clip_ops.h"
#include "mib/core/kinematics.h"
#include "mib/core/mirror.h"
#include "mib/core/profile.h"
#include "mib/offline/bvh.h"
#include "mib/offline/error.h"
#include "mib/offline/glb.h"
#include "mib/offline/html_player.h"
#include "mib/offline/profile_io.h"
#include "mib/offline/scene_import.h"

namespace mib::cli {
namespace {

struct ConvertOptions {
  std::string input;
  std::string output;
  double fps = 0.0;
  double scale = 1.0;
  bool mirror = false;
  std::string profile;
  bool fps_given = false;
  bool scale_given = false;
};

std::string lower_extension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension;
}

bool is_scene_extension(std::string_view extension) {
  return extension == ".fbx" || extension == ".gltf" || extension == ".glb";
}

// True if both paths name the same file: the same existing file (through links or different
// spellings), or the same normalised path when the output does not exist yet.
bool same_file(const std::string& a, const std::string& b) {
  std::error_code error;
  if (std::filesystem::equivalent(a, b, error)) return true;
  std::error_code error_a, error_b;
  const auto canonical_a = std::filesystem::weakly_canonical(a, error_a);
  const auto canonical_b = std::filesystem::weakly_canonical(b, error_b);
  return !error_a && !error_b && canonical_a == canonical_b;
}

// File units -> metres, from the unit guess_length_unit names; centimetres if it cannot tell, with
// a note when the unit matters (`quiet` is false: GLB output).
double unit_scale_of(std::string_view unit, const std::string& input, bool quiet) {
  if (unit == "m") return 1.0;
  if (unit == "cm") return 0.01;
  if (unit == "mm") return 0.001;
  if (unit == "inch") return 0.0254;
  if (quiet) return 0.01;
  std::fprintf(stderr,
               "mib convert: note: cannot tell the length unit of %s; assuming centimetres "
               "(give --profile with a unit_scale to override)\n",
               input.c_str());
  return 0.01;
}

void check_positive(double value, const char* option) {
  if (!(value > 0) || !std::isfinite(value)) {
    throw Error(fmt::format("{} must be a positive, finite number, got {}", option, value));
  }
}

// What convert takes from a profile: unit_scale, mirror_pairs and mirror_axis. Without --profile,
// the unit comes from the body height and the mirror axis is X. With one, its keys override a
// profile derived from the clip, or, for skeletons derive_profile cannot handle (it wants two
// limb pairs and facing bones, which convert does not need), a base of the unit guess and the
// name-based mirror pairs. Only the fields used here are checked.
SkeletonProfile load_profile(const ConvertOptions& options, const Clip& clip, bool unit_matters) {
  SkeletonProfile base;
  base.mirror_axis = 0;
  if (options.profile.empty()) {
    base.unit_scale = unit_scale_of(guess_length_unit(clip), options.input, !unit_matters);
    return base;
  }
  std::error_code error;
  if (!std::filesystem::is_regular_file(options.profile, error)) {
    throw Error(fmt::format("{}: no such file", options.profile));
  }
  try {
    base = derive_profile(clip);
  } catch (const Error&) {
    base.unit_scale = unit_scale_of(guess_length_unit(clip), options.input, !unit_matters);
    base.mirror_pairs = mirror_pairs(clip.skeleton, mirror_map_from_names(clip.skeleton));
  }
  SkeletonProfile profile = read_profile(options.profile, base);
  if (!(profile.unit_scale > 0) || !std::isfinite(profile.unit_scale)) {
    throw Error(fmt::format("{}: unit_scale must be a positive number, got {}", options.profile,
                            profile.unit_scale));
  }
  if (profile.mirror_axis < 0 || profile.mirror_axis > 2) {
    throw Error(fmt::format("{}: mirror_axis must be x, y or z", options.profile));
  }
  return profile;
}

// HTML output: the clip in metres (`unit_scale`: its units -> metres) as a player page.
void write_html(const Clip& clip, double unit_scale, const ConvertOptions& options) {
  Clip metres = clip;
  scale_clip(&metres, unit_scale);
  HtmlAnimation animation;
  animation.title = std::filesystem::path(options.input).filename().string();
  animation.skeleton = metres.skeleton;
  animation.fps = metres.fps();
  for (const Pose& pose : metres.frames) {
    animation.frames.push_back(forward_kinematics(metres.skeleton, pose));
  }
  write_html_player(animation, options.output);
}

void run_convert(const ConvertOptions& options) {
  if (options.fps_given) check_positive(options.fps, "--fps");
  if (options.scale_given) check_positive(options.scale, "--scale");
  const std::string in_extension = lower_extension(options.input);
  const std::string out_extension = lower_extension(options.output);
  if (in_extension != ".bvh" && !is_scene_extension(in_extension)) {
    throw Error(fmt::format("{}: unknown input extension '{}' (expected .bvh, .fbx, .gltf or .glb)",
                            options.input, in_extension));
  }
  if (out_extension != ".bvh" && out_extension != ".glb" && out_extension != ".html") {
    throw Error(fmt::format("{}: unknown output extension '{}' (expected .bvh, .glb or .html)",
                            options.output, out_extension));
  }
  std::error_code error;
  if (!std::filesystem::is_regular_file(options.input, error)) {
    throw Error(fmt::format("{}: no such file", options.input));
  }
  if (same_file(options.input, options.output)) {
    throw Error(fmt::format("{}: refusing to overwrite the input file; choose another output",
                            options.output));
  }

  Clip clip;
  if (in_extension == ".bvh") {
    clip = read_bvh(options.input);
    if (options.fps_given && std::abs(options.fps - clip.fps()) > 1e-9 * options.fps) {
      clip = resample(clip, options.fps);
    }
  } else {
    SceneImportOptions import_options;
    if (options.fps_given) import_options.fps = options.fps;
    clip = import_scene(options.input, import_options);
  }

  const SkeletonProfile profile = load_profile(options, clip, out_extension != ".bvh");
  const double input_unit_scale = profile.unit_scale;

  if (options.scale_given && options.scale != 1.0) scale_clip(&clip, options.scale);

  if (options.mirror) {
    MirrorMap map;
    if (!options.profile.empty() && !profile.mirror_pairs.empty()) {
      std::string problem;
      if (!mirror_map_from_pairs(clip.skeleton, profile.mirror_pairs, &map, &problem)) {
        throw Error(fmt::format("{}: mirror pairs: {}", options.profile, problem));
      }
    } else {
      map = mirror_map_from_names(clip.skeleton);
    }
    bool any_pair = false;
    for (size_t j = 0; j < map.size(); ++j) any_pair = any_pair || map[j] != static_cast<int>(j);
    if (!any_pair) {
      std::fprintf(stderr,
                   "mib convert: warning: no left/right joint pairs found; mirroring reflects the "
                   "motion but swaps no limbs\n");
    }
    clip = mirror_clip(clip, map, profile.mirror_axis);
  }

  if (out_extension == ".bvh") {
    write_bvh(clip, options.output);
  } else if (out_extension == ".html") {
    write_html(clip, input_unit_scale / options.scale, options);
  } else {
    GlbWriteOptions glb_options;
    glb_options.unit_scale = input_unit_scale / options.scale;
    write_glb(clip, options.output, glb_options);
  }
  std::printf("wrote %s: %d frames at %g fps, %d joints\n", options.output.c_str(),
              clip.num_frames(), clip.fps(), clip.skeleton.num_joints());
}

}  // namespace

void register_convert_command(CLI::App& app) {
  auto options = std::make_shared<ConvertOptions>();
  CLI::App* command = app.add_subcommand(
      "convert",
      "Convert motion between BVH, FBX, glTF and GLB; optionally resample, rescale or "
      "mirror it");
  command->add_option("input", options->input, "Input file: .bvh, .fbx, .gltf or .glb")->required();
  command
      ->add_option("-o,--output", options->output,
                   "Output file: .bvh, .glb or .html (a page that plays the clip)")
      ->required();
  CLI::Option* fps = command->add_option(
      "--fps", options->fps, "Frame rate of the output (BVH input is resampled: lerp + slerp)");
  CLI::Option* scale = command->add_option(
      "--scale", options->scale,
      "Multiply all lengths by this (a unit change: GLB output stays the same size in metres)");
  command->add_flag("--mirror", options->mirror,
                    "Mirror left and right (pairs from the profile, else from the joint names)");
  command->add_option("--profile", options->profile,
                      "Skeleton profile JSON: unit_scale, mirror_pairs and mirror_axis are used");
  command->footer(
      "GLB and HTML output are in metres; the input's unit comes from the profile, else from its "
      "body height.\n"
      "Examples:\n"
      "  mib convert walk.bvh -o walk.glb\n"
      "  mib convert walk.bvh -o walk.html                  # open in a browser, works offline\n"
      "  mib convert walk.bvh -o walk60.bvh --fps 60\n"
      "  mib convert walk.bvh -o walk_m.bvh --scale 0.01     # centimetres -> metres\n"
      "  mib convert walk.bvh -o walk_mirrored.bvh --mirror --profile lafan1.json\n"
      "  mib convert take.fbx -o take.bvh --fps 30");
  command->callback([options, fps, scale] {
    options->fps_given = fps->count() > 0;
    options->scale_given = scale->count() > 0;
    run_convert(*options);
  });
}

}  // namespace mib::cli
