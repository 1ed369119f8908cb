// `mib prepare`: build a training dataset file (.mibdata) from motion clips.
//
//   mib prepare --profile P.json --data DIR... --split train|test|all --phases DIR|none
//               --out D.mibdata [--offset-min 1] [--offset-max 60] [--seed S] [--no-mirror]
//               [--styles] [--skip-missing-phases] [--no-goal-outputs]
//               [--target-velocity-dropout P] [-q]
//
// Reads one clip at a time (memory stays bounded), shows progress on stderr and prints a summary
// on stdout. The same arguments give a byte-identical file. docs/dataset_format.md describes the
// file and the sampling.
#include <fmt/core.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "commands.h"
#include "mib/offline/dataset_builder.h"
#include "mib/offline/dataset_split.h"
#include "mib/offline/error.h"
#include "mib/offline/profile_io.h"

namespace mib::cli {
namespace {

struct PrepareOptions {
  std::string profile;
  std::vector<std::string> data;
  std::string split;
  std::string phases;
  std::string out;
  double offset_min = 1.0;
  double offset_max = 60.0;
  uint64_t seed = 1;
  double target_velocity_dropout = 0.0;
  bool no_mirror = false;
  bool styles = false;
  bool skip_missing_phases = false;
  bool no_goal_outputs = false;
  bool quiet = false;
};

std::string duration_text(double seconds) {
  const long long s = static_cast<long long>(seconds + 0.5);
  if (s >= 3600) return fmt::format("{}h{:02}m", s / 3600, (s % 3600) / 60);
  if (s >= 60) return fmt::format("{}m{:02}s", s / 60, s % 60);
  return fmt::format("{}s", s);
}

std::string size_text(double bytes) {
  if (bytes >= 1e9) return fmt::format("{:.2f} GB", bytes / 1e9);
  if (bytes >= 1e6) return fmt::format("{:.1f} MB", bytes / 1e6);
  return fmt::format("{:.0f} kB", bytes / 1e3);
}

// The progress line: redrawn in place on a terminal, a line every few seconds in a log.
class Progress {
 public:
  explicit Progress(bool enabled)
      : enabled_(enabled), interactive_(enabled && ::isatty(::fileno(stderr)) != 0) {}

  void update(const DatasetBuildProgress& p) {
    if (!enabled_) return;
    const auto now = Clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const bool last = p.clips_done == p.clips_total;
    const double interval = interactive_ ? 0.1 : 5.0;
    if (!last && printed_ && std::chrono::duration<double>(now - last_print_).count() < interval) {
      return;
    }
    printed_ = true;
    last_print_ = now;
    const double rate = elapsed > 0.0 ? p.clips_done / elapsed : 0.0;
    std::string line = fmt::format(
        "mib: preparing {}/{} clips ({} %), {:.1f} clips/s, {} samples", p.clips_done,
        p.clips_total, 100 * p.clips_done / std::max(p.clips_total, 1), rate, p.samples);
    if (last) {
      line += ", took " + duration_text(elapsed);
    } else if (rate > 0.0) {
      line += ", ETA " + duration_text((p.clips_total - p.clips_done) / rate);
    }
    if (interactive_) {
      std::fprintf(stderr, "\r%s\033[K%s", line.c_str(), last ? "\n" : "");
    } else {
      std::fprintf(stderr, "%s\n", line.c_str());
    }
    std::fflush(stderr);
  }

 private:
  using Clock = std::chrono::steady_clock;
  bool enabled_;
  bool interactive_;
  Clock::time_point start_ = Clock::now();
  Clock::time_point last_print_;
  bool printed_ = false;
};

void run_prepare(const PrepareOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  DatasetSplit split = DatasetSplit::kAll;
  if (!parse_dataset_split(o.split, &split)) {
    throw Error("--split " + o.split + ": expected train, test or all");
  }
  if (!(o.offset_min > 0.0) || !(o.offset_max >= o.offset_min)) {
    throw Error(fmt::format("--offset-min {} / --offset-max {}: need 0 < min <= max", o.offset_min,
                            o.offset_max));
  }
  DatasetBuildOptions options;
  options.profile = read_profile(o.profile);
  if (options.profile.name.empty()) {
    options.profile.name = std::filesystem::path(o.profile).stem().string();
  }
  const std::vector<std::string> files = find_motion_files(o.data);
  options.clips = select_split(files, split);
  options.vocabulary_clips = files;
  if (options.clips.empty()) {
    throw Error(fmt::format("no clips in the {} split of {} ({} .bvh files found)", o.split,
                            o.data.size() == 1 ? o.data[0] : "the --data paths", files.size()));
  }
  options.split = dataset_split_name(split);
  if (o.phases != "none") {
    std::error_code ec;
    if (!std::filesystem::is_directory(o.phases, ec)) {
      throw Error("--phases " + o.phases + ": no such folder (give a phase folder, or none)");
    }
    options.phases_dir = o.phases;
  }
  options.skip_missing_phases = o.skip_missing_phases;
  options.mirror = !o.no_mirror;
  options.styles = o.styles;
  options.goal_outputs = !o.no_goal_outputs;
  options.offset_min = o.offset_min;
  options.offset_max = o.offset_max;
  options.seed = o.seed;
  options.target_velocity_dropout = o.target_velocity_dropout;
  const std::filesystem::path out_dir = std::filesystem::path(o.out).parent_path();
  if (!out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
  }

  Progress progress(!o.quiet);
  const DatasetBuildResult result =
      build_dataset(options, o.out, [&](const DatasetBuildProgress& p) { progress.update(p); });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(o.out, ec);
  const FeatureDims& d = result.dims;
  std::printf("%s",
              fmt::format("wrote {}: {} samples, input {}, output {} (J {}, C {}, P {}, S {}), "
                          "{} clips, {} sequences, {}, {:.1f} s\n",
                          o.out, result.samples, result.input_size, result.output_size, d.joints,
                          d.contacts, d.phase_channels, d.styles, result.clips, result.sequences,
                          size_text(static_cast<double>(ec ? 0 : bytes)), seconds)
                  .c_str());
  if (!result.skipped.empty()) {
    std::printf("%s", fmt::format("skipped {} clips, e.g. {}\n", result.skipped.size(),
                                  result.skipped.front())
                          .c_str());
  }
}

}  // namespace

void register_prepare_command(CLI::App& app) {
  auto options = std::make_shared<PrepareOptions>();
  CLI::App* command =
      app.add_subcommand("prepare", "Build a training dataset (.mibdata) from motion clips");
  command->add_option("--profile", options->profile, "Skeleton profile JSON (profiles/*.json)")
      ->required()
      ->type_name("P.json");
  command->add_option("--data", options->data, "BVH files or folders (searched recursively)")
      ->required()
      ->type_name("DIR");
  command
      ->add_option("--split", options->split,
                   "train, test or all (Bandai Namco: takes ending in 0 are test; LaFAN1: "
                   "subject 4; dog: the five listed takes)")
      ->required()
      ->type_name("SPLIT");
  command
      ->add_option("--phases", options->phases,
                   "Folder of phase files (<stem>.phases, <stem>.mirror.phases), or none")
      ->required()
      ->type_name("DIR|none");
  command->add_option("--out", options->out, "The dataset file to write")
      ->required()
      ->type_name("D.mibdata");
  command->add_option("--offset-min", options->offset_min, "Shortest target offset, frames")
      ->capture_default_str();
  command->add_option("--offset-max", options->offset_max, "Longest target offset, frames")
      ->capture_default_str();
  command->add_option("--seed", options->seed, "Seed of the target offsets")->capture_default_str();
  command
      ->add_option("--target-velocity-dropout", options->target_velocity_dropout,
                   "Share of samples (0..1) whose target velocities are zeroed, so a model "
                   "also reaches keyframes of unknown velocity")
      ->capture_default_str();
  command->add_flag("--no-mirror", options->no_mirror, "Leave out the mirrored clips");
  command->add_flag("--styles", options->styles,
                    "One-hot style labels from the clips' label files (Bandai Namco)");
  command->add_flag("--skip-missing-phases", options->skip_missing_phases,
                    "Skip clips without phase files instead of failing");
  command->add_flag("--no-goal-outputs", options->no_goal_outputs,
                    "Leave out the goal-frame outputs (no bi-directional control)");
  command->add_flag("-q,--quiet", options->quiet, "No progress on stderr");
  command->footer(
      "Examples:\n"
      "  mib prepare --profile profiles/bandai-namco.json --data .data/bandai-namco \\\n"
      "              --split train --phases .data/phases/bandai-namco --styles \\\n"
      "              --out .data/datasets/bandai-namco-train.mibdata\n"
      "  mib prepare --profile profiles/lafan1.json --data .data/lafan1 --split train \\\n"
      "              --phases none --out .data/datasets/lafan1-train-nophases.mibdata");
  command->callback([options] { run_prepare(*options); });
}

}  // namespace mib::cli
