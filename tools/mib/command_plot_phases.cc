// `mib plot-phases`: draw phase files as an SVG picture like the paper's Fig. 3 (phase_plot.h).
//
//   mib plot-phases --phases FILE.phases [--phases FILE2.phases ...] -o out.svg
//                   [--profile P.json | --names a,b,...] [--from S] [--to S] [--manifold]
//
// Each file becomes a panel of one row per channel, all on one time axis. Channel labels come from
// --names, else from the profile's contact bones (contact phases have one channel per contact
// sensor, in profile order), else "channel N".
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "mib/offline/error.h"
#include "mib/offline/file_util.h"
#include "mib/offline/phase_file.h"
#include "mib/offline/phase_plot.h"
#include "mib/offline/profile_io.h"

namespace mib::cli {
namespace {

struct PlotPhasesOptions {
  std::vector<std::string> phases;
  std::string output;
  std::string profile;
  std::vector<std::string> names;
  std::string title;
  double from_s = 0.0;
  double to_s = 0.0;
  bool manifold = false;
  int width = 1100;
};

void run_plot_phases(const PlotPhasesOptions& options) {
  if (options.to_s != 0.0 && options.to_s <= options.from_s) {
    throw Error("--to must be later than --from");
  }
  std::vector<PhaseFile> files;
  for (const std::string& path : options.phases) files.push_back(read_phase_file(path));
  PhasePlotOptions plot;
  plot.title = options.title;
  plot.begin_s = options.from_s;
  plot.end_s = options.to_s;
  plot.manifold = options.manifold;
  plot.width_px = options.width;
  plot.channel_names = options.names;
  if (plot.channel_names.empty() && !options.profile.empty()) {
    for (const ContactBone& bone : read_profile(options.profile).contacts) {
      plot.channel_names.push_back(bone.bone);
    }
  }
  write_file_atomically(options.output, phase_plot_svg(files, plot));
  std::fprintf(stderr, "mib: wrote %s\n", options.output.c_str());
}

}  // namespace

void register_plot_phases_command(CLI::App& app) {
  auto options = std::make_shared<PlotPhasesOptions>();
  CLI::App* command = app.add_subcommand(
      "plot-phases", "Draw phase files as an SVG: phase, amplitude (and manifold) per channel");
  command->add_option("--phases", options->phases, "A phase file; repeat to stack several")
      ->required()
      ->check(CLI::ExistingFile)
      ->type_name("FILE.phases");
  command->add_option("-o,--output", options->output, "The SVG to write")
      ->required()
      ->type_name("out.svg");
  command
      ->add_option("--profile", options->profile,
                   "Label the channels with this profile's contact bones (contact phases)")
      ->check(CLI::ExistingFile)
      ->type_name("P.json");
  command->add_option("--names", options->names, "Channel labels, comma-separated")
      ->delimiter(',')
      ->type_name("A,B,...");
  command->add_option("--title", options->title, "Title (default: the clip's file name)");
  command->add_option("--from", options->from_s, "Start of the time range shown, in seconds")
      ->check(CLI::NonNegativeNumber)
      ->type_name("S");
  command->add_option("--to", options->to_s, "End of the time range shown, in seconds")
      ->check(CLI::NonNegativeNumber)
      ->type_name("S");
  command->add_flag("--manifold", options->manifold, "Also draw a sin(2 pi p) and a cos(2 pi p)");
  command->add_option("--width", options->width, "Width in pixels")
      ->check(CLI::Range(400, 20000))
      ->capture_default_str();
  command->footer(
      "The SVG is self-contained; for a bitmap use an SVG renderer, e.g.\n"
      "  rsvg-convert -o walk.png walk.svg\n"
      "Example:\n"
      "  mib plot-phases --phases walk.phases --phases walk.mirror.phases \\\n"
      "      --profile profiles/bandai-namco.json --from 1 --to 3 --manifold -o walk.svg");
  command->callback([options] { run_plot_phases(*options); });
}

}  // namespace mib::cli
