// `mib generate`: in-between keyframes with a trained model and write the motion as BVH (and GLB).
//
//   mib generate --model M --from A.bvh:120 --to B.bvh:300 --frames 60 -o out.bvh
//   mib generate --model M --keys keys.json -o out.bvh [--glb out.glb] [--html out.html]
//   mib generate --model M --keys saved.json --data DIR -o out.bvh   (clips named relative to DIR,
//                                                                      as mib serve saves them)
//
// The output uses the model's skeleton and the clips' length unit, at the model's frame rate:
// `--context` frames of the start clip before the start frame, then the generated frames up to
// and including the last key. docs/keys_format.md describes the keys file.
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "commands.h"
#include "mib/authoring/clip_frame_cache.h"
#include "mib/authoring/clip_roots.h"
#include "mib/authoring/keys_generation.h"
#include "mib/core/rotation.h"
#include "mib/offline/bvh.h"
#include "mib/offline/error.h"
#include "mib/offline/file_util.h"
#include "mib/offline/glb.h"
#include "mib/offline/html_player.h"
#include "mib/offline/keys_file.h"
#include "mib/runtime/model.h"

namespace mib::cli {
namespace {

struct GenerateOptions {
  std::string model;
  std::string from, to;
  int frames = 0;
  std::string keys;
  std::vector<std::string> data;
  std::string output;
  std::string glb;
  std::string html;
  int context = 10;
  bool no_foot_ik = false;
  bool plant_toes = false;
  bool no_bidirectional = false;
  bool spread_arrival = false;
  bool no_segment_plants = false;
  double trajectory_control = -1.0;
  bool quiet = false;
};

// --html: the output as a player page, in metres, with the keys marked.
void write_generate_html(const std::string& output, const std::string& html,
                         const KeysGeneration& generated, double fps) {
  HtmlAnimation animation;
  animation.title = std::filesystem::path(output).filename().string() + " (mib generate)";
  animation.skeleton = generated.skeleton_metres;
  animation.fps = fps;
  animation.frames = generated.world_frames;
  animation.key_frames = generated.key_frames;
  animation.key_labels = generated.key_labels;
  animation.context_frames = generated.context_frames;
  write_html_player(animation, html);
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
  KeysGenerationOptions options;
  if (simple) {
    plan.start = parse_clip_frame(o.from, "--from");
    KeySpec key;
    key.pose = parse_clip_frame(o.to, "--to");
    key.time_s = o.frames / fps;
    plan.keys.push_back(key);
    options.start_name = "--from";
    options.key_name = "--to";
  } else if (o.data.empty()) {
    plan = read_keys_file(o.keys);
  } else {
    // Checked under its path (for messages), then parsed under its bare file name so that the
    // clip names stay as written, relative to the data folders rather than to the file's folder.
    const std::string text = read_file(o.keys);
    parse_keys_file(text, o.keys);
    plan = parse_keys_file(text, std::filesystem::path(o.keys).filename().string());
    plan.path = o.keys;
  }
  if (!o.data.empty()) {
    const ClipRoots roots(o.data);
    if (simple) {
      const auto resolve = [&roots](ClipFrameRef* ref, const char* option) {
        if (!std::filesystem::path(ref->clip).is_absolute()) {
          ref->clip = roots.resolve(ref->clip, option);
        }
      };
      resolve(&plan.start, "--from");
      resolve(&plan.keys[0].pose, "--to");
    } else {
      resolve_plan_clips(roots, /*allow_absolute=*/true, &plan);
    }
  }
  options.context = o.context;
  options.foot_ik = !o.no_foot_ik;
  options.plant_toes = o.plant_toes;
  options.bidirectional = !o.no_bidirectional;
  options.spread_arrival_error = o.spread_arrival;
  options.plant_feet_over_segment = !o.no_segment_plants;
  if (o.trajectory_control >= 0.0) options.trajectory_control = o.trajectory_control;

  ClipFrameCache clips(model);
  const KeysGeneration generated = generate_from_keys(model, plan, options, &clips);

  write_bvh(generated.clip, o.output);
  if (!o.glb.empty()) {
    GlbWriteOptions glb_options;
    glb_options.unit_scale = model.profile.unit_scale;
    write_glb(generated.clip, o.glb, glb_options);
  }
  const int steps = generated.generated_steps;
  std::printf("wrote %s: %d frames at %g fps (%d context, %d generated), %zu keys, %.2f ms/frame\n",
              o.output.c_str(), generated.clip.num_frames(), fps, generated.context_frames, steps,
              generated.key_frames.size(), steps > 0 ? 1000.0 * generated.seconds / steps : 0.0);
  if (generated.diverged_frames > 0) {
    std::fprintf(stderr,
                 "mib: warning: the model diverged on %d of %d frames; the runtime replaced those "
                 "outputs with the last sane ones, so the motion there is not the model's\n",
                 generated.diverged_frames, steps);
  }
  if (!o.quiet) {
    for (size_t k = 0; k < generated.reach.size(); ++k) {
      const ReachError& r = generated.reach[k];
      std::string line =
          fmt::format("  key {} at frame {}{}: reach error before correction", k + 1,
                      generated.key_frames[k], plan.keys[k].partial() ? " (partial)" : "");
      if (r.pinned > 0) {
        line += fmt::format(" {:.1f} cm, {:.1f} deg", 100.0 * r.position_m,
                            radians_to_degrees(r.rotation_rad));
      }
      if (r.effectors > 0) {
        line += fmt::format("{} effectors {:.1f} cm (max {:.1f} cm)", r.pinned > 0 ? ";" : "",
                            100.0 * r.effector_m, 100.0 * r.effector_max_m);
      }
      if (r.pinned == 0 && r.effectors == 0) line += " none (nothing pinned)";
      std::printf("%s\n", line.c_str());
      // A target out of reach of its limb when the key came is missed; say so.
      if (r.residual_m > 1e-3) {
        std::printf(
            "  warning: key %zu: its constraints are missed by %.1f mm after the correction\n",
            k + 1, 1000.0 * r.residual_m);
      }
    }
  }
  if (!o.glb.empty()) std::printf("wrote %s\n", o.glb.c_str());
  if (!o.html.empty()) {
    write_generate_html(o.output, o.html, generated, fps);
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
  command->add_option("--data", options->data,
                      "Data folder(s) to look relative clip names up in (the first that has the "
                      "clip), as mib serve does, instead of beside the keys file");
  command->add_option("-o,--output", options->output, "Output BVH file")->required();
  command->add_option("--glb", options->glb, "Also write a GLB file (skeleton + animation)");
  command->add_option("--html", options->html,
                      "Also write an HTML page that plays the motion (opens offline in a browser)");
  command
      ->add_option("--context", options->context,
                   "Frames of the start clip to put before the start frame")
      ->capture_default_str();
  command->add_flag("--no-foot-ik", options->no_foot_ik, "Do not lock the feet");
  command
      ->add_flag("--plant-toes", options->plant_toes,
                 "Also hold toe tips near the floor where they touched it, frame by frame on "
                 "the output (the streaming runtime's toe planting: use it with "
                 "--no-segment-plants)")
      ->excludes("--no-foot-ik");
  command->add_flag("--no-bidirectional", options->no_bidirectional,
                    "Ego-centric predictions only (the paper's ablation)");
  command->add_flag("--spread-arrival", options->spread_arrival,
                    "Spread the network's error on arriving at each key over the key's whole "
                    "segment instead of blending into the key over its last tenth (closer to "
                    "the motion capture; planted feet may slide where the error is large)");
  command
      ->add_flag("--no-segment-plants", options->no_segment_plants,
                 "Do not plant the feet over each generated segment (hold each foot's time on "
                 "the floor at one place, moving it in the air): feet as the streaming runtime "
                 "locks them frame by frame")
      ->excludes("--no-foot-ik");
  command->add_option("--trajectory-control", options->trajectory_control,
                      "How strongly a path replaces the predicted trajectory, 0..1");
  command->add_flag("-q,--quiet", options->quiet, "Print only the summary line");
  command->footer(
      "Examples:\n"
      "  mib generate --model models/bandai-namco.mib --from examples/walk_normal.bvh:40 \\\n"
      "      --to examples/run_normal.bvh:20 --frames 45 -o out.bvh\n"
      "  mib generate --model models/bandai-namco.mib --keys examples/keys.json -o out.bvh "
      "--glb out.glb\n"
      "  mib generate --model models/bandai-namco.mib --keys saved.json --data examples -o "
      "out.bvh");
  command->callback([options] { run_generate(*options); });
}

}  // namespace mib::cli
