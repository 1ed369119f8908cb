// `mib phases`: extract per-frame phases of motion files with a trained Periodic Autoencoder.
//
//   mib phases --model pae.pt --data DIR... --out DIR [--split all|train|test] [--profile P.json]
//
// For every clip and its mirror, the network runs on the window centred at each frame, and the
// phase, frequency, amplitude and offset of every channel go to a phase file in the output folder
// (`<stem>.phases`, `<stem>.mirror.phases`; format in mib/offline/phase_file.h). Only phase files
// are written, so the input data are never touched.
#include <fmt/core.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "mib/eval/progress.h"
#include "mib/offline/bvh.h"
#include "mib/offline/error.h"
#include "mib/offline/phase_file.h"
#include "mib/train/pae_input.h"
#include "mib/train/pae_model.h"
#include "mib/train/pae_trainer.h"
#include "phase_inputs.h"

namespace mib::cli {
namespace {

namespace fs = std::filesystem;

// Files read and extracted together: enough to keep both reading threads busy, few enough that
// the curves of a batch stay small.
constexpr size_t kFilesPerBatch = 64;

struct PhasesOptions {
  std::string model;
  std::vector<std::string> data;
  std::string out;
  std::string split = "all";
  std::string profile;
  int threads = 2;
  bool quiet = false;
};

void run_phases(const PhasesOptions& options) {
  if (options.threads < 1) throw Error("--threads must be at least 1");
  train::set_torch_threads(options.threads);
  const train::PaeModel model = train::PaeModel::load(options.model);
  const std::vector<std::string> files = phase_input_files(options.data, options.split);

  // Phase files are named by the clip's stem, so two clips with one stem would overwrite each
  // other's phases: refuse before writing anything.
  std::map<std::string, std::string> stems;
  for (const std::string& file : files) {
    const std::string name = phase_file_name(file, false);
    const auto [it, added] = stems.emplace(name, file);
    if (!added) {
      throw Error(fmt::format("{} and {} would both write {}: extract them into separate folders",
                              it->second, file, name));
    }
  }

  const Clip first = read_bvh(files.front());
  SkeletonProfile profile;
  if (!options.profile.empty()) {
    profile = read_profile_for(options.profile, first, files.front());
  } else if (!model.profile_json().empty()) {
    profile = parse_profile_for(model.profile_json(), options.model + " (its recorded profile)",
                                first, files.front());
  } else {
    throw Error(options.model + " records no profile: give --profile");
  }
  if (std::abs(profile.frame_rate - model.fps()) > 1e-6 * model.fps()) {
    throw Error(fmt::format(
        "the profile's frame rate ({} Hz) differs from the one {} was trained at ({} Hz)",
        profile.frame_rate, options.model, model.fps()));
  }

  std::error_code error;
  fs::create_directories(options.out, error);
  if (!fs::is_directory(options.out)) {
    throw Error(options.out + ": cannot create the output folder" +
                (error ? ": " + error.message() : ""));
  }

  eval::ProgressLine progress(stderr, isatty(fileno(stderr)) != 0);
  if (!options.quiet) progress.start("extracting phases");
  int written = 0;
  int short_clips = 0;
  for (size_t start = 0; start < files.size(); start += kFilesPerBatch) {
    const std::vector<std::string> batch(
        files.begin() + static_cast<long>(start),
        files.begin() + static_cast<long>(std::min(files.size(), start + kFilesPerBatch)));
    const std::vector<train::PaeClip> clips = train::read_pae_clips(
        batch, profile, model.options().cutoff_hz, /*mirrored=*/true, options.threads);
    for (size_t i = 0; i < clips.size(); ++i) {
      const train::PaeClip& clip = clips[i];
      if (clip.num_joints != model.num_joints()) {
        throw Error(fmt::format("{} has {} joints; {} was trained on {}", clip.path,
                                clip.num_joints, options.model, model.num_joints()));
      }
      short_clips += clip.curves.rows() < model.window_samples() && !clip.mirrored;
      PhaseFile phases;
      phases.series = model.extract(clip.curves);
      phases.mirrored = clip.mirrored;
      phases.source = fs::path(clip.path).filename().string();
      write_phase_file(
          phases, (fs::path(options.out) / phase_file_name(clip.path, clip.mirrored)).string());
      ++written;
      // Clips come as original then mirror.
      if (!options.quiet && clip.mirrored) {
        progress.update("", static_cast<long long>(start + (i + 1) / 2),
                        static_cast<long long>(files.size()), "files");
      }
    }
  }
  if (!options.quiet) progress.finish();
  std::fprintf(stderr, "mib: wrote %d phase files (%zu clips and their mirrors) into %s\n", written,
               files.size(), options.out.c_str());
  if (short_clips > 0) {
    std::fprintf(stderr,
                 "mib: note: %d clips are shorter than one window (%d frames); their windows "
                 "repeat the end frames, so their phases are less reliable\n",
                 short_clips, model.window_samples());
  }
}

}  // namespace

void register_phases_command(CLI::App& app) {
  auto options = std::make_shared<PhasesOptions>();
  CLI::App* command = app.add_subcommand(
      "phases", "Write per-frame phase files of motion files with a trained phase model");
  command->add_option("--model", options->model, "A checkpoint written by mib train-phases")
      ->required()
      ->type_name("pae.pt");
  command->add_option("--data", options->data, "Folders (searched recursively) or BVH files")
      ->required()
      ->type_name("DIR");
  command->add_option("--out", options->out, "Folder for the phase files (created if needed)")
      ->required()
      ->type_name("DIR");
  command->add_option("--split", options->split, "Which clips: train, test or all")
      ->check(CLI::IsMember({"train", "test", "all"}))
      ->capture_default_str();
  command
      ->add_option("--profile", options->profile,
                   "Skeleton profile JSON; default: the one the model was trained with")
      ->type_name("P.json");
  command->add_option("--threads", options->threads, "LibTorch and file-reading threads")
      ->capture_default_str();
  command->add_flag("-q,--quiet", options->quiet, "No progress on stderr");
  command->footer(
      "Writes <stem>.phases and <stem>.mirror.phases per clip: one line per frame with the\n"
      "phase (cycles), frequency (Hz), amplitude and offset of each channel. Windows at the clip\n"
      "ends repeat the first/last frame; clips shorter than a window get phases all the same.\n"
      "Examples:\n"
      "  mib phases --model pae-bandai.pt --data $MIB_DATA/bandai-namco \\\n"
      "             --out $MIB_DATA/phases/bandai-namco\n"
      "  mib phases --model pae-lafan1.pt --data $MIB_DATA/lafan1 --split test --out phases/");
  command->callback([options] { run_phases(*options); });
}

}  // namespace mib::cli
